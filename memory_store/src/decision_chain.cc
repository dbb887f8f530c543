#include "decision_chain.h"

#include <utility>

namespace locomem::memory {

Result<DecisionRecord> RecordOfRow(StoredDecision row) {
  LOCOMEM_ASSIGN_OR_RETURN(DecisionRecord r, ParseDecisionBody(row.body));
  r.stored_body = std::move(row.body);
  r.prev_sha256 = std::move(row.prev_sha256);
  r.record_sha256 = std::move(row.record_sha256);
  r.seq = row.seq;
  return r;
}

std::string ColumnMismatch(const StoredDecision& s, const DecisionRecord& r) {
  if (s.ns != r.ns) return "its namespace column differs from its body";
  if (s.seq != r.seq)
    return "its seq column (" + std::to_string(s.seq) + ") differs from its body (" + std::to_string(r.seq) +
           "): moved";
  if (s.event_id != r.event_id) return "its event_id column differs from its body";
  if (s.session_id != r.session_id) return "its session_id column differs from its body";
  if (s.principal != r.principal) return "its principal column differs from its body";
  if (s.capture_time != r.capture_time) return "its capture_time column differs from its body";
  if (s.final_mode != static_cast<std::int64_t>(r.final_mode))
    return "its final_mode column differs from its body";
  if (s.needs_confirmation != r.needs_confirmation)
    return "its needs_confirmation column differs from its body";
  return "";
}

std::optional<ChainBreak> ChainWalker::Next(const StoredDecision& row) {
  auto broken = [&](std::string event_id, std::string why) {
    return ChainBreak{ns_, row.seq, std::move(event_id), std::move(why)};
  };
  auto parsed = ParseDecisionBody(row.body);
  if (!parsed.ok()) return broken(row.event_id, "its body does not parse: " + parsed.status().message());
  if (std::string why = ColumnMismatch(row, *parsed); !why.empty()) return broken(parsed->event_id, why);
  if (ChainSha256(row.prev_sha256, row.body) != row.record_sha256)
    return broken(parsed->event_id, "its hash does not match its contents: edited");
  if (row.seq != expected_)
    return broken(parsed->event_id,
                  "expected seq " + std::to_string(expected_) + ": a record before it was deleted");
  if (row.prev_sha256 != prev_)
    return broken(parsed->event_id, "its prev_sha256 is not the previous record's hash");
  prev_ = row.record_sha256;
  ++expected_;
  return std::nullopt;
}

std::optional<ChainHead> ChainWalker::head() const {
  if (expected_ == 1) return std::nullopt;
  return ChainHead{ns_, expected_ - 1, prev_};
}

}  // namespace locomem::memory
