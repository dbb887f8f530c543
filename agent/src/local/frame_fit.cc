#include "frame_fit.h"

#include <algorithm>
#include <cmath>

namespace locomem::agent::local {
namespace {

/// Unit-length mean of the selected descriptors; empty when none.
std::vector<float> Centroid(const std::vector<std::vector<float>>& pooled, const std::vector<int>& labels,
                            int mode, const std::function<bool(std::size_t)>& use) {
  std::vector<double> sum;
  for (std::size_t i = 0; i < pooled.size(); ++i) {
    if (labels[i] != mode || !use(i) || pooled[i].empty()) continue;
    if (sum.empty()) sum.assign(pooled[i].size(), 0.0);
    for (std::size_t d = 0; d < sum.size() && d < pooled[i].size(); ++d) sum[d] += pooled[i][d];
  }
  double norm = 0.0;
  for (double v : sum) norm += v * v;
  if (norm <= 0.0) return {};
  norm = std::sqrt(norm);
  std::vector<float> c(sum.size());
  for (std::size_t d = 0; d < sum.size(); ++d) c[d] = static_cast<float>(sum[d] / norm);
  return c;
}

double Dot(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) s += static_cast<double>(a[i]) * b[i];
  return s;
}

}  // namespace

ModeDist FrameFold::Classify(std::size_t i) const {
  if (i >= cos.size()) return Uniform();
  return FrameDistribution(cos[i], scale);
}

FrameFold FitFrameFolds(const std::vector<std::vector<float>>& pooled, const std::vector<int>& labels,
                        const std::vector<int>& block_of) {
  FrameFold f;
  const std::size_t n = pooled.size();
  f.cos.assign(n, {});
  const int blocks = block_of.empty() ? 0 : *std::max_element(block_of.begin(), block_of.end()) + 1;
  for (int k = 0; k < blocks; ++k) {
    std::array<std::vector<float>, kModeCount> centroids;
    for (int m = 0; m < kModeCount; ++m) {
      centroids[static_cast<std::size_t>(m)] =
          Centroid(pooled, labels, m, [&](std::size_t i) { return block_of[i] != k; });
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (block_of[i] != k) continue;
      for (int m = 0; m < kModeCount; ++m) {
        const auto& c = centroids[static_cast<std::size_t>(m)];
        f.cos[i][static_cast<std::size_t>(m)] =
            c.empty() || pooled[i].empty() ? std::nan("") : Dot(c, pooled[i]);
      }
    }
  }
  double best_loss = 1e300;
  for (int g = 0; g <= 30; ++g) {
    const double scale = std::pow(300.0, g / 30.0);
    double loss = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      loss -=
          std::log(std::max(1e-12, FrameDistribution(f.cos[i], scale)[static_cast<std::size_t>(labels[i])]));
    }
    if (loss < best_loss) {
      best_loss = loss;
      f.scale = scale;
    }
  }
  return f;
}

FrameClassifier FitFrameClassifier(const std::vector<std::vector<float>>& pooled,
                                   const std::vector<int>& labels, double scale) {
  FrameClassifier c;
  c.scale = scale;
  for (int m = 0; m < kModeCount; ++m) {
    c.centroids[static_cast<std::size_t>(m)] = Centroid(pooled, labels, m, [](std::size_t) { return true; });
  }
  return c;
}

void FrameFigures(std::size_t n, const std::vector<int>& labels,
                  const std::function<SourceOutputs(std::size_t)>& frame_sources, const FusionModel& model,
                  FusionFitReport& report) {
  std::array<int, kModeCount> seen{}, right{};
  int all_right = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // The frames' own terms, each with weight 1: what the frames say,
    // whatever weight the fusion then gives them.
    const SourceOutputs s = frame_sources(i);
    const ModeDist z = FramesLogits(s.frame_cues, s.frame_model, 1.0, 1.0, model.source_floor);
    // A tie at the top (no cue fired) names no mode: it is not a right answer.
    ModeDist sorted = z;
    std::sort(sorted.begin(), sorted.end(), std::greater<>());
    const bool ok = sorted[0] > sorted[1] + 1e-12 && ArgMax(z) == labels[i];
    ++seen[static_cast<std::size_t>(labels[i])];
    right[static_cast<std::size_t>(labels[i])] += ok ? 1 : 0;
    all_right += ok ? 1 : 0;
  }
  for (std::size_t m = 0; m < seen.size(); ++m) {
    report.frames_accuracy_per_mode[m] = seen[m] > 0 ? static_cast<double>(right[m]) / seen[m] : std::nan("");
  }
  report.frames_accuracy = n > 0 ? static_cast<double>(all_right) / static_cast<double>(n) : 0.0;
}

void CountCues(const VisualEvidence& vis, Mode truth, FusionFitReport& report) {
  struct Cue {
    const char* name;
    bool fired;
    std::initializer_list<Mode> supports;
  };
  const Cue cues[] = {
      {"hazard_overhead", vis.hazard_overhead, {Mode::kLowSpace}},
      {"enclosed_above", vis.enclosed_above, {Mode::kLowSpace, Mode::kSittingDown, Mode::kStandingUp}},
      {"camera_down",
       vis.moving_down,
       {Mode::kConstructionLadderDown, Mode::kVerticalLadderDown, Mode::kStairDescension}},
      {"path_obstacle", vis.obstacle_ahead, {Mode::kSteppingOverBox, Mode::kSteppingOverPipe}},
  };
  for (const Cue& c : cues) {
    auto it = std::find_if(report.cues.begin(), report.cues.end(),
                           [&](const FusionFitReport::CueCount& k) { return k.cue == c.name; });
    if (it == report.cues.end()) it = report.cues.insert(report.cues.end(), {c.name, 0, 0});
    if (!c.fired) continue;
    ++it->fired;
    if (std::find(c.supports.begin(), c.supports.end(), truth) != c.supports.end()) ++it->supported_true;
  }
}

}  // namespace locomem::agent::local
