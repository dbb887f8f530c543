// Internal: the numerical part of fitting the fusion model: the penalised
// multinomial log-loss minimised by projected Newton, the temperature grid,
// and the log-loss of a set of predictions.
#pragma once

#include <array>
#include <vector>

#include "fusion.h"

namespace locomem::agent::local {

/// One labelled event as the fit sees it.
struct FitSample {
  TermMatrix terms{};
  int label = 0;             ///< ModeIndex of the true mode
  double discrepancy = 0.0;  ///< command vs scene (for the temperature)
  SourceOutputs sources;     ///< kept for the nested figures
  double weight = 1.0;       ///< its share of the loss
  std::size_t event = 0;     ///< index of the walk event it came from
};

using Weights = std::array<double, kFusionTermCount>;

/// argmin over w >= 0 of sum_i weight_i * -log softmax(X_i w)[y_i] + l2/2 |w - prior|^2.
Weights FitWeights(const std::vector<FitSample>& samples, const Weights& prior, double l2);

/// The temperature T0 and conflict slope s of least log-loss of
/// softmax(z_i / (T0 (1 + s d_i))) over the grid T0 in [0.05, 5] (geometric,
/// 41 points), s in {0, 0.25, ..., 8}.
struct TemperatureFit {
  double temperature = 1.0;
  double conflict_slope = 0.0;
};
TemperatureFit FitTemperature(const std::vector<ModeDist>& logits, const std::vector<int>& labels,
                              const std::vector<double>& discrepancy);

/// Mean -log p[label] (p floored at 1e-12).
double LogLoss(const std::vector<ModeDist>& probs, const std::vector<int>& labels);

}  // namespace locomem::agent::local
