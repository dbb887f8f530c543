// Internal: a probability (or score) vector over the 12 modes and helpers.
#pragma once

#include <array>
#include <string>

#include "locomem/modes.h"

namespace locomem::agent::local {

/// Index ModeIndex(m). Probabilities sum to 1 unless documented otherwise.
using ModeDist = std::array<double, kModeCount>;

/// Short names used in rules (index into ModeDist).
enum M : int { kCDwn = 0, kCUp, kVDwn, kVUp, kLGN, kLSN, kSD, kSU, kSAsc, kSDsc, kSoB, kSoP };

ModeDist Uniform();
/// Normalises in place to sum 1 (uniform when the sum is not positive).
void Normalise(ModeDist& d);
/// (1 - eps) * d + eps * uniform.
ModeDist WithFloor(const ModeDist& d, double eps);
int ArgMax(const ModeDist& d);
/// Normalised Shannon entropy in [0, 1].
double NormalisedEntropy(const ModeDist& d);
/// "Stair Ascension 0.62, Vertical Ladder Up Climbing 0.20" (top n above min).
std::string DescribeTop(const ModeDist& d, int n = 3, double min_p = 0.05);

}  // namespace locomem::agent::local
