// Decision records for the report tests: an ordinary answer and the ways the
// page must flag one (guard interventions, confirmations, degraded answers,
// revisions, hostile text).
#pragma once

#include <string>

#include "locomem/memory/decision.h"

namespace locomem::testing {

/// An ordinary answer of `session` at capture time `t`: allowed, the local
/// backend, two stage timings, the grid's hash only.
inline memory::DecisionRecord ReportRecord(const std::string& event_id, const std::string& session, double t,
                                           Mode mode = Mode::kLevelGround, double p = 0.8) {
  memory::DecisionRecord r;
  r.event_id = event_id;
  r.session_id = session;
  r.principal = "gateway-a";
  r.capture_time = t;
  r.received_at = t + 0.010;
  r.answered_at = t + 0.052;
  r.command = "I'm walking forward";
  r.grid_sha256 = std::string(64, 'a');
  r.condition = memory::DecisionCondition::kStmLtm;
  memory::SourceDistribution fused;
  fused.source = memory::EvidenceSource::kFused;
  fused.p.fill((1.0 - p) / (kModeCount - 1));
  fused.p[static_cast<std::size_t>(ModeIndex(mode))] = p;
  r.evidence.push_back(fused);
  r.guard = memory::GuardAction::kAllowed;
  r.original_mode = mode;
  r.previous_mode = mode;
  r.final_mode = mode;
  r.final_probability = p;
  r.timings = {{"stm_read", 0.12}, {"perceive", 14.5}, {"guard", 0.01}};
  r.backend = "local";
  r.model_id = "local";
  r.calibration_model_id = "cold-default-1";
  return r;
}

/// The guard replaced the model's `said` by `answered`.
inline memory::DecisionRecord Replaced(memory::DecisionRecord r, Mode said, Mode answered) {
  r.guard = memory::GuardAction::kReplaced;
  r.original_mode = said;
  r.final_mode = answered;
  return r;
}

/// The guard answered the conservative mode; the worker must confirm.
inline memory::DecisionRecord Conservative(memory::DecisionRecord r, Mode said) {
  r.guard = memory::GuardAction::kConservative;
  r.original_mode = said;
  r.final_mode = Mode::kLevelGround;
  r.needs_confirmation = true;
  return r;
}

/// Text that runs or breaks out of its element unless escaped.
inline constexpr const char* kHostileCommand =
    "<script>document.body.setAttribute('data-pwned','1')</script>\"'><img src=x "
    "onerror=\"document.body.setAttribute('data-pwned','2')\">";

}  // namespace locomem::testing
