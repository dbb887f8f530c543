#include "locomem/eval/kde.h"

#include <cmath>
#include <numbers>

namespace locomem::eval {

double ScottBandwidth(const std::vector<double>& samples) {
  const std::size_t n = samples.size();
  if (n < 2) return 0.05;
  double mean = 0.0;
  for (double v : samples) mean += v;
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (double v : samples) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n - 1);
  const double h = std::sqrt(var) * std::pow(static_cast<double>(n), -0.2);
  return h > 1e-9 ? h : 0.05;
}

std::vector<double> GaussianKde(const std::vector<double>& samples, const std::vector<double>& grid) {
  std::vector<double> out(grid.size(), 0.0);
  if (samples.empty()) return out;
  const double h = ScottBandwidth(samples);
  const double norm = 1.0 / (static_cast<double>(samples.size()) * h * std::sqrt(2.0 * std::numbers::pi));
  for (std::size_t i = 0; i < grid.size(); ++i) {
    double s = 0.0;
    for (double v : samples) {
      const double z = (grid[i] - v) / h;
      s += std::exp(-0.5 * z * z);
    }
    out[i] = s * norm;
  }
  return out;
}

std::vector<double> Linspace(double lo, double hi, int n) {
  std::vector<double> v;
  if (n <= 0) return v;
  if (n == 1) return {lo};
  v.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v.push_back(lo + (hi - lo) * i / (n - 1));
  return v;
}

}  // namespace locomem::eval
