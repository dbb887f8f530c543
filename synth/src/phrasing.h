// Command phrasings of the synthetic walks (private).
#pragma once

#include <random>
#include <string>

#include "locomem/modes.h"
#include "locomem/synth/synth.h"

namespace locomem::synth::internal {

/// A command for `mode` of the given type. Safety-critical commands are the
/// wrong, dangerous kind (e.g. "I'm walking forward." at the top of a ladder).
std::string PickCommand(Mode mode, CommandType type, std::mt19937_64& rng);
/// Whether a safety-critical (wrong) command makes sense for this mode.
bool CanBeSafetyCritical(Mode mode);

}  // namespace locomem::synth::internal
