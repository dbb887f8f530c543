#include "mode_dist.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

namespace locomem::agent::local {

ModeDist Uniform() {
  ModeDist d;
  d.fill(1.0 / kModeCount);
  return d;
}

void Normalise(ModeDist& d) {
  double sum = 0.0;
  for (double& v : d) {
    if (!(v > 0.0) || !std::isfinite(v)) v = 0.0;
    sum += v;
  }
  if (sum <= 0.0) {
    d = Uniform();
    return;
  }
  for (double& v : d) v /= sum;
}

ModeDist WithFloor(const ModeDist& d, double eps) {
  ModeDist out;
  for (int i = 0; i < kModeCount; ++i) out[i] = (1.0 - eps) * d[i] + eps / kModeCount;
  return out;
}

int ArgMax(const ModeDist& d) {
  // Ties go to the lowest index: deterministic.
  return static_cast<int>(std::max_element(d.begin(), d.end()) - d.begin());
}

double NormalisedEntropy(const ModeDist& d) {
  double h = 0.0;
  for (double p : d) {
    if (p > 0.0) h -= p * std::log(p);
  }
  return std::clamp(h / std::log(static_cast<double>(kModeCount)), 0.0, 1.0);
}

std::string DescribeTop(const ModeDist& d, int n, double min_p) {
  std::vector<int> idx(kModeCount);
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return d[a] > d[b]; });
  std::string out;
  for (int k = 0; k < n && k < kModeCount; ++k) {
    const int i = idx[k];
    if (k > 0 && d[i] < min_p) break;
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.2f", d[i]);
    if (!out.empty()) out += ", ";
    out += std::string(ModeName(ModeAt(i))) + buf;
  }
  return out;
}

}  // namespace locomem::agent::local
