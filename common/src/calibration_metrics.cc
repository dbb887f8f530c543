#include "locomem/calibration_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace locomem {

double BrierScore(const std::vector<double>& confidence, const std::vector<bool>& correct) {
  const std::size_t n = std::min(confidence.size(), correct.size());
  if (n == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = confidence[i] - (correct[i] ? 1.0 : 0.0);
    sum += d * d;
  }
  return sum / static_cast<double>(n);
}

double ExpectedCalibrationError(const std::vector<double>& confidence, const std::vector<bool>& correct,
                                int bins) {
  const std::size_t n = std::min(confidence.size(), correct.size());
  if (n == 0 || bins < 1) return 0.0;
  std::vector<double> conf_sum(static_cast<std::size_t>(bins), 0.0);
  std::vector<double> acc_sum(static_cast<std::size_t>(bins), 0.0);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double c = std::clamp(confidence[i], 0.0, 1.0);
    const auto b = static_cast<std::size_t>(std::min(static_cast<int>(std::floor(c * bins)), bins - 1));
    conf_sum[b] += c;
    acc_sum[b] += correct[i] ? 1.0 : 0.0;
    ++count[b];
  }
  double ece = 0.0;
  for (std::size_t b = 0; b < static_cast<std::size_t>(bins); ++b) {
    if (count[b] == 0) continue;
    ece += static_cast<double>(count[b]) / static_cast<double>(n) *
           std::abs(acc_sum[b] / count[b] - conf_sum[b] / count[b]);
  }
  return ece;
}

}  // namespace locomem
