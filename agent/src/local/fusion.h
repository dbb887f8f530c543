// Internal: log-linear fusion of the evidence sources into calibrated
// probabilities and the four perception scores.
#pragma once

#include "command_model.h"
#include "locomem/agent/local/local_backend.h"
#include "memory_evidence.h"
#include "visual_model.h"

namespace locomem::agent::local {

struct FusionResult {
  ModeDist probabilities{};
  Mode mode = Mode::kLevelGround;
  Scores scores;
  /// Frames + STM combined (without the command): what the situation says.
  ModeDist context{};
  Mode context_mode = Mode::kLevelGround;
  double ltm_influence = 0.0;    ///< effective weight the LTM vote got
  double place_influence = 0.0;  ///< effective weight the place-memory vote got
};

/// `ltm` may be null (Perceive), `place` too (no place recall). Deterministic.
FusionResult Fuse(const CommandEvidence& cmd, const VisualEvidence& vis, const StmEvidence& stm,
                  const PlaceEvidence* place, const LtmEvidence* ltm, const LocalBackendConfig& cfg);

}  // namespace locomem::agent::local
