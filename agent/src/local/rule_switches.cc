// The names of the local backend's cue and rule switches (LocalRules).
#include <array>

#include "locomem/agent/local/local_backend.h"

namespace locomem::agent::local {

std::span<const LocalRuleSwitch> LocalRuleSwitches() {
  using R = LocalRules;
  static constexpr std::array kSwitches = {
      LocalRuleSwitch{"hazard_overhead", &R::hazard_overhead},
      LocalRuleSwitch{"enclosed_above", &R::enclosed_above},
      LocalRuleSwitch{"camera_down", &R::camera_down},
      LocalRuleSwitch{"path_obstacle", &R::path_obstacle},
      LocalRuleSwitch{"after_level_walk", &R::after_level_walk},
      LocalRuleSwitch{"after_ladder_up", &R::after_ladder_up},
      LocalRuleSwitch{"along_surfaces", &R::along_surfaces},
      LocalRuleSwitch{"negation", &R::negation},
      LocalRuleSwitch{"posture_on_objects", &R::posture_on_objects},
      LocalRuleSwitch{"up_off_seat", &R::up_off_seat},
      LocalRuleSwitch{"walk_over", &R::walk_over},
      LocalRuleSwitch{"climb_over", &R::climb_over},
      LocalRuleSwitch{"seat_alone", &R::seat_alone},
      LocalRuleSwitch{"unnamed_obstacles", &R::unnamed_obstacles},
      LocalRuleSwitch{"stairs_first", &R::stairs_first},
      LocalRuleSwitch{"walking_gait", &R::walking_gait},
      LocalRuleSwitch{"beneath_low_space", &R::beneath_low_space},
  };
  return kSwitches;
}

}  // namespace locomem::agent::local
