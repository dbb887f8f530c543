// Calibration figures of a set of answers: how well their confidences match
// how often they are right. One definition for the evaluator (docs/METHOD.md,
// "Metrics") and the local backend's fusion fit.
#pragma once

#include <vector>

namespace locomem {

/// mean((confidence - correct)^2) over the pairs; 0 for an empty input.
double BrierScore(const std::vector<double>& confidence, const std::vector<bool>& correct);

/// Expected calibration error with `bins` equal-width bins of the
/// confidence (clamped to [0, 1]): sum over bins of (n_b / n) * |accuracy_b -
/// mean confidence_b|; 0 for an empty input.
double ExpectedCalibrationError(const std::vector<double>& confidence, const std::vector<bool>& correct,
                                int bins = 10);

}  // namespace locomem
