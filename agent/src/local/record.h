// Internal: turns the evidence and the fusion result into the Perception
// record (fields, chain of thought, summary).
#pragma once

#include <string_view>

#include "fusion.h"
#include "locomem/types.h"

namespace locomem::agent::local {

struct EvidenceBundle {
  std::string_view command;
  const CommandEvidence* cmd = nullptr;
  const VisualFeatures* features = nullptr;
  const VisualEvidence* vis = nullptr;
  const ModeDist* frame_model = nullptr;  ///< the site's frame classifier (uniform without one)
  const StmEvidence* stm = nullptr;
  const PlaceEvidence* place = nullptr;  ///< null or empty without place recall
  const LtmEvidence* ltm = nullptr;      ///< null in Perceive
  const FusionResult* fused = nullptr;
  const FusionModel* model = nullptr;
};

Perception BuildPerception(const EvidenceBundle& b);

}  // namespace locomem::agent::local
