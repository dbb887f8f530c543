#include "locomem/service/result_convert.h"

#include <google/protobuf/util/json_util.h>

#include "locomem/service/convert.h"

namespace locomem::service {

std::optional<agent::Condition> ConditionFromProto(v1::Condition c) {
  switch (c) {
    case v1::NO_MEM:
      return agent::Condition::kNoMem;
    case v1::STM_ONLY:
      return agent::Condition::kStmOnly;
    case v1::STM_LTM:
      return agent::Condition::kStmLtm;
    default:
      return std::nullopt;
  }
}

v1::Condition ConditionToProto(agent::Condition c) {
  switch (c) {
    case agent::Condition::kNoMem:
      return v1::NO_MEM;
    case agent::Condition::kStmOnly:
      return v1::STM_ONLY;
    case agent::Condition::kStmLtm:
      return v1::STM_LTM;
  }
  return v1::CONDITION_UNSPECIFIED;
}

v1::PredictResult PredictResultToProto(const agent::PredictionResult& r) {
  v1::PredictResult out;
  out.set_event_id(r.event_id);
  out.set_session_id(r.session_id);
  out.set_timestamp(r.timestamp);
  out.set_revision(0);
  out.set_provisional(false);
  ToProto(r.final, out.mutable_perception());
  ToProto(r.initial, out.mutable_initial());
  out.set_clarity(r.clarity);
  out.set_threshold(r.threshold);
  out.set_refined(r.refined);
  for (const auto& h : r.retrieved) ToProto(h, out.add_retrieved(), /*with_embeddings=*/false);
  auto* g = out.mutable_guard();
  g->set_overridden(r.guard.overridden);
  g->set_original_mode(ToProto(r.guard.original_mode));
  if (r.guard.previous_mode) g->set_previous_mode(ToProto(*r.guard.previous_mode));
  g->set_reason(r.guard.reason);
  g->set_needs_confirmation(r.guard.needs_confirmation);
  g->set_kept(r.guard.kept);
  out.set_backend(r.backend);
  out.set_fallback_reason(r.fallback_reason);
  out.set_degraded(r.degraded);
  out.set_condition(ConditionToProto(r.condition));
  for (const auto& t : r.timings) {
    auto* pt = out.add_timings();
    pt->set_stage(t.stage);
    pt->set_ms(t.ms);
  }
  out.set_llm_tokens(r.llm_tokens);
  if (r.heard) {
    auto* t = out.mutable_transcript();
    t->set_text(r.heard->transcript);
    t->set_confidence(r.heard->confidence);
    t->set_recognizer(r.heard->recognizer);
    t->set_used_as_command(r.heard->is_command);
    t->set_audio_seconds(r.heard->audio_seconds);
    t->set_decode_ms(r.heard->decode_ms);
    t->set_fallback_reason(r.heard->fallback_reason);
  }
  return out;
}

std::optional<Mode> ModeFromSpelling(std::string_view text) {
  v1::LocomotionMode m{};
  if (v1::LocomotionMode_Parse(std::string(text), &m) && m != v1::LOCOMOTION_MODE_UNSPECIFIED)
    return static_cast<Mode>(static_cast<int>(m));
  return ModeFromName(text);
}

Result<std::string> ApiJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions o;
  o.always_print_primitive_fields = true;
  std::string out;
  const auto s = google::protobuf::util::MessageToJsonString(message, &out, o);
  if (!s.ok()) return Internal("cannot print the result as JSON: " + std::string(s.message()));
  return out;
}

}  // namespace locomem::service
