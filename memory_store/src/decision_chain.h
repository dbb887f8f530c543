// What both decision stores (SQLite, PostgreSQL) share when they read the
// records back: one stored row as its columns hold it, and the walk that
// verifies a namespace's hash chain (docs/DECISIONS.md, "The hash chain"),
// so that either store names a break with the same reason.
//
// Thread safety: plain values; a ChainWalker is used by one thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "locomem/memory/decision.h"
#include "locomem/memory/decision_log.h"

namespace locomem::memory {

/// One row of a decisions table: the indexed columns as stored (which must
/// agree with the body), the body byte for byte, and the two hashes.
struct StoredDecision {
  std::string ns;
  std::int64_t seq = 0;
  std::string event_id;
  std::string session_id;
  std::string principal;
  double capture_time = 0.0;
  std::int64_t final_mode = 0;
  bool needs_confirmation = false;
  std::string body;
  std::string prev_sha256;
  std::string record_sha256;
};

/// The record of a row: parsed from its body, the chain fields from their
/// columns, `seq` the stored one (page tokens follow the stored order).
/// DATA_LOSS when the body does not parse.
Result<DecisionRecord> RecordOfRow(StoredDecision row);

/// Why a row's columns disagree with its parsed body; empty when they agree.
std::string ColumnMismatch(const StoredDecision& row, const DecisionRecord& parsed);

/// Checks one namespace's rows, fed in stored seq order, and stops at the
/// first broken link.
class ChainWalker {
 public:
  explicit ChainWalker(std::string ns) : ns_(std::move(ns)), prev_(kGenesisSha256) {}
  /// Checks the next row; the break when it is the first broken one. After a
  /// break the walk is over (further rows are not checked).
  std::optional<ChainBreak> Next(const StoredDecision& row);
  /// The intact records seen.
  [[nodiscard]] std::int64_t records() const { return expected_ - 1; }
  /// The newest intact record; nullopt when none.
  [[nodiscard]] std::optional<ChainHead> head() const;

 private:
  std::string ns_;
  std::string prev_;
  std::int64_t expected_ = 1;
};

}  // namespace locomem::memory
