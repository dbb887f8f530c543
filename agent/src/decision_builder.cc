// The decision record of one answer (docs/DECISIONS.md).
#include "decision_builder.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "locomem/digest.h"
#include "locomem/memory/decision_inputs.h"
#include "replay_context.h"

namespace locomem::agent {
namespace {

memory::GuardAction ActionOf(const GuardVerdict& v) {
  if (!v.checked) return memory::GuardAction::kNotRun;
  if (v.overridden)
    return v.needs_confirmation ? memory::GuardAction::kConservative : memory::GuardAction::kReplaced;
  if (v.kept) return memory::GuardAction::kKept;
  return memory::GuardAction::kAllowed;
}

/// The final mode's probability: from the distribution when the backend gave
/// one, else the confidence (which the guard set to it for a replacement).
double ProbabilityOf(const Perception& p) {
  if (p.mode_probabilities.size() == static_cast<std::size_t>(kModeCount)) {
    return p.mode_probabilities[static_cast<std::size_t>(ModeIndex(p.mode))];
  }
  return p.scores.confidence;
}

}  // namespace

memory::DecisionCondition RecordedCondition(Condition c) {
  switch (c) {
    case Condition::kNoMem:
      return memory::DecisionCondition::kNoMem;
    case Condition::kStmOnly:
      return memory::DecisionCondition::kStmOnly;
    case Condition::kStmLtm:
      break;
  }
  return memory::DecisionCondition::kStmLtm;
}

Condition ConditionOfRecord(memory::DecisionCondition c) {
  switch (c) {
    case memory::DecisionCondition::kNoMem:
      return Condition::kNoMem;
    case memory::DecisionCondition::kStmOnly:
      return Condition::kStmOnly;
    case memory::DecisionCondition::kStmLtm:
      break;
  }
  return Condition::kStmLtm;
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

memory::DecisionRecord BuildDecisionRecord(const PredictionResult& committed, const DeferredStore& d,
                                           const RequestOptions& opts) {
  const PredictionResult& a = opts.decision_answered != nullptr ? *opts.decision_answered : committed;
  const memory::DecisionContext& ctx = opts.decision_context;
  memory::DecisionRecord rec;
  rec.event_id = a.event_id;
  rec.session_id = a.session_id;
  rec.ns = d.ns;
  rec.principal = ctx.principal;
  rec.capture_time = a.timestamp;
  rec.received_at = ctx.received_at;
  rec.answered_at = a.decided_at;
  rec.command = d.command;
  if (a.heard) {
    rec.input = a.heard->is_command ? memory::CommandInput::kSpeech : memory::CommandInput::kTextWithSpeech;
    rec.transcript = a.heard->transcript;
    rec.asr_confidence = a.heard->confidence;
    rec.recognizer = a.heard->recognizer;
  }
  rec.grid_sha256 = ctx.grid_sha256;
  rec.audio_sha256 = ctx.audio_sha256;
  rec.condition = RecordedCondition(a.condition);
  rec.evidence = a.evidence;
  rec.guard = ActionOf(a.guard);
  rec.original_mode = a.guard.original_mode;
  rec.previous_mode = a.guard.previous_mode;
  rec.needs_confirmation = a.final.needs_confirmation || a.guard.needs_confirmation;
  rec.final_mode = a.final.mode;
  rec.final_probability = ProbabilityOf(a.final);
  rec.refined = a.refined;
  rec.degraded = a.degraded;
  if (opts.decision_answered != nullptr) {
    rec.revisions.push_back(
        {committed.final.mode, ProbabilityOf(committed.final), WallSeconds(), committed.backend});
  }
  rec.timings.reserve(a.timings.size());
  for (const auto& t : a.timings) rec.timings.push_back({t.stage, t.ms});
  rec.config_hash = ctx.config_hash;
  rec.config_version = ctx.config_version;
  rec.backend = a.backend;
  rec.model_id = a.model_id;
  rec.calibration_model_id = a.calibration_model_id;
  if (ctx.inputs != nullptr && KeepsInputs(ctx.keep_inputs, rec)) {
    // The bytes alone do not replay an answer: what memory said goes with them.
    auto kept = std::make_shared<memory::DecisionInputs>(*ctx.inputs);
    kept->context = EncodeReplayContext(d, a, ctx);
    rec.memory_sha256 = Sha256Hex(kept->context);
    rec.inputs = std::move(kept);
  }
  return rec;
}

void RecordAlone(memory::DecisionRecorder& recorder, memory::DecisionRecord& record, PredictionResult& r) {
  if (Status s = recorder.AddDecision(record); !s.ok()) {
    spdlog::error("decision record of event {} (session {}) not written: {}", r.event_id, r.session_id,
                  s.ToString());
    const std::string why = "decision record not written: " + s.ToString();
    r.fallback_reason = r.fallback_reason.empty() ? why : r.fallback_reason + "; " + why;
    return;
  }
  r.decision_sha256 = record.record_sha256;
}

}  // namespace locomem::agent
