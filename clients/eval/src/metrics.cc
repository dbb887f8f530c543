#include "locomem/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace locomem::eval {
namespace {
double SafeDiv(double a, double b) {
  return b == 0.0 ? 0.0 : a / b;
}
}  // namespace

ClassificationReport Classify(const std::vector<int>& y_true, const std::vector<int>& y_pred) {
  ClassificationReport r;
  const std::size_t n = std::min(y_true.size(), y_pred.size());
  r.count = static_cast<int>(n);
  if (n == 0) return r;
  std::set<int> labels(y_true.begin(), y_true.begin() + static_cast<std::ptrdiff_t>(n));
  labels.insert(y_pred.begin(), y_pred.begin() + static_cast<std::ptrdiff_t>(n));
  std::map<int, int> tp, fp, fn;
  int correct = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (y_true[i] == y_pred[i]) {
      ++tp[y_true[i]];
      ++correct;
    } else {
      ++fp[y_pred[i]];
      ++fn[y_true[i]];
    }
  }
  r.accuracy = static_cast<double>(correct) / static_cast<double>(n);
  double total_support = 0.0;
  for (int label : labels) {
    ClassScores c;
    const double t = tp[label];
    c.precision = SafeDiv(t, t + fp[label]);
    c.recall = SafeDiv(t, t + fn[label]);
    c.f1 = SafeDiv(2.0 * c.precision * c.recall, c.precision + c.recall);
    c.support = tp[label] + fn[label];
    r.per_class[label] = c;
    total_support += c.support;
    r.weighted.precision += c.precision * c.support;
    r.weighted.recall += c.recall * c.support;
    r.weighted.f1 += c.f1 * c.support;
    r.macro.precision += c.precision;
    r.macro.recall += c.recall;
    r.macro.f1 += c.f1;
  }
  r.weighted.precision = SafeDiv(r.weighted.precision, total_support);
  r.weighted.recall = SafeDiv(r.weighted.recall, total_support);
  r.weighted.f1 = SafeDiv(r.weighted.f1, total_support);
  const double k = static_cast<double>(labels.size());
  r.macro.precision /= k;
  r.macro.recall /= k;
  r.macro.f1 /= k;
  return r;
}

std::vector<std::vector<int>> ConfusionMatrix(const std::vector<int>& y_true, const std::vector<int>& y_pred,
                                              int num_labels) {
  std::vector<std::vector<int>> m(static_cast<std::size_t>(num_labels),
                                  std::vector<int>(static_cast<std::size_t>(num_labels), 0));
  const std::size_t n = std::min(y_true.size(), y_pred.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (y_true[i] < 0 || y_true[i] >= num_labels || y_pred[i] < 0 || y_pred[i] >= num_labels) continue;
    ++m[static_cast<std::size_t>(y_true[i])][static_cast<std::size_t>(y_pred[i])];
  }
  return m;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (values[hi] - values[lo]) * (rank - static_cast<double>(lo));
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double s = 0.0;
  for (double v : values) s += v;
  return s / static_cast<double>(values.size());
}

}  // namespace locomem::eval
