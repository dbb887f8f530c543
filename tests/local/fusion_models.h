// Test helper: the cold default fusion model with some sources switched off.
#pragma once

#include <initializer_list>
#include <memory>

#include "locomem/agent/local/fusion_model.h"

namespace locomem::agent::local {

/// ColdDefaultFusionModel with the weights of `off` set to 0.
inline std::shared_ptr<const FusionModel> ColdModelWithout(std::initializer_list<FusionTerm> off) {
  FusionModel m = ColdDefaultFusionModel();
  for (FusionTerm t : off) m.weight(t) = 0.0;
  m.id = "cold-default-ablated";
  return std::make_shared<const FusionModel>(std::move(m));
}

}  // namespace locomem::agent::local
