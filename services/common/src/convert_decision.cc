#include "locomem/service/convert_decision.h"

#include "locomem/memory/decision_log.h"
#include "locomem/service/convert.h"

namespace locomem::service {

void ToProto(const memory::DecisionRecord& in, v1::DecisionRecord* out) {
  out->set_event_id(in.event_id);
  out->set_session_id(in.session_id);
  out->set_namespace_(in.ns);
  out->set_principal(in.principal);
  out->set_seq(in.seq);
  out->set_capture_time(in.capture_time);
  out->set_final_mode(ToProto(in.final_mode));
  out->set_needs_confirmation(in.needs_confirmation);
  out->set_body(in.stored_body);
  out->set_prev_sha256(in.prev_sha256);
  out->set_record_sha256(in.record_sha256);
}

Result<memory::DecisionRecord> FromProto(const v1::DecisionRecord& in) {
  LOCOMEM_ASSIGN_OR_RETURN(memory::DecisionRecord r, memory::ParseDecisionBody(in.body()));
  r.stored_body = in.body();
  r.prev_sha256 = in.prev_sha256();
  r.record_sha256 = in.record_sha256();
  r.seq = in.seq();  // the stored order, which page tokens follow
  return r;
}

void ToProto(const memory::DecisionFeedback& in, v1::DecisionFeedback* out) {
  out->set_confirmed_mode(ToProto(in.confirmed_mode));
  out->set_principal(in.principal);
  out->set_at(in.at);
  out->set_decision_seq(in.decision_seq);
  out->set_decision_sha256(in.decision_sha256);
}

memory::DecisionFeedback FromProto(const v1::DecisionFeedback& in, const std::string& ns,
                                   const std::string& event_id) {
  memory::DecisionFeedback f;
  f.ns = ns;
  f.event_id = event_id;
  const auto mode = ModeFromProto(in.confirmed_mode(), "confirmed_mode");
  f.confirmed_mode = mode.ok() ? *mode : Mode::kLevelGround;
  f.principal = in.principal();
  f.at = in.at();
  f.decision_seq = in.decision_seq();
  f.decision_sha256 = in.decision_sha256();
  return f;
}

void ToProto(const memory::DecisionRecord& record, v1::DecisionWrite* out) {
  out->set_body(memory::CanonicalDecisionBody(record));
  if (record.inputs != nullptr) ToProto(*record.inputs, out->mutable_inputs());
}

Result<memory::DecisionRecord> FromProto(const v1::DecisionWrite& in) {
  auto parsed = memory::ParseDecisionBody(in.body());
  if (!parsed.ok()) return InvalidArgument("decision.body: " + parsed.status().message());
  memory::DecisionRecord r = std::move(*parsed);
  if (r.event_id.empty()) return InvalidArgument("decision.body: event_id is empty");
  r.seq = 0;
  // What the store will hash must read back as this record (a number out of
  // range would not: JSON has no infinity).
  if (!memory::ParseDecisionBody(memory::CanonicalDecisionBody(r)).ok())
    return InvalidArgument("decision.body: a value does not survive the canonical serialisation");
  r.prev_sha256.clear();
  r.record_sha256.clear();
  if (in.has_inputs()) r.inputs = std::make_shared<const memory::DecisionInputs>(FromProto(in.inputs()));
  return r;
}

void ToProto(const memory::DecisionInputs& in, v1::DecisionInputsBytes* out) {
  out->set_grid(in.grid);
  out->set_audio(in.audio);
  out->set_context(in.context);
}

memory::DecisionInputs FromProto(const v1::DecisionInputsBytes& in) {
  memory::DecisionInputs out;
  out.grid = in.grid();
  out.audio = in.audio();
  out.context = in.context();
  return out;
}

}  // namespace locomem::service
