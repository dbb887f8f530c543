#include "fusion_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace locomem::agent::local {
namespace {

using Vec = Eigen::Matrix<double, kFusionTermCount, 1>;
using Mat = Eigen::Matrix<double, kFusionTermCount, kFusionTermCount>;

Vec ToVec(const Weights& w) {
  Vec v;
  for (int t = 0; t < kFusionTermCount; ++t) v(t) = w[static_cast<std::size_t>(t)];
  return v;
}

Weights ToWeights(const Vec& v) {
  Weights w{};
  for (int t = 0; t < kFusionTermCount; ++t) w[static_cast<std::size_t>(t)] = v(t);
  return w;
}

/// Penalised loss, and optionally its gradient and Hessian, at w.
double Objective(const std::vector<FitSample>& samples, const Vec& w, const Vec& prior, double l2, Vec* grad,
                 Mat* hess) {
  double f = 0.5 * l2 * (w - prior).squaredNorm();
  if (grad) *grad = l2 * (w - prior);
  if (hess) *hess = l2 * Mat::Identity();
  Eigen::Matrix<double, kModeCount, kFusionTermCount> x;
  for (const FitSample& s : samples) {
    for (int t = 0; t < kFusionTermCount; ++t) {
      for (int m = 0; m < kModeCount; ++m) x(m, t) = s.terms[static_cast<std::size_t>(t)][m];
    }
    Eigen::Matrix<double, kModeCount, 1> z = x * w;
    const double mx = z.maxCoeff();
    Eigen::Matrix<double, kModeCount, 1> p = (z.array() - mx).exp();
    const double sum = p.sum();
    p /= sum;
    f += -s.weight * (z(s.label) - mx - std::log(sum));
    if (grad) {
      Eigen::Matrix<double, kModeCount, 1> r = p;
      r(s.label) -= 1.0;
      *grad += s.weight * (x.transpose() * r);
    }
    if (hess) {
      const Eigen::Matrix<double, kModeCount, kModeCount> cov =
          Eigen::Matrix<double, kModeCount, kModeCount>(p.asDiagonal()) - p * p.transpose();
      *hess += s.weight * (x.transpose() * cov * x);
    }
  }
  return f;
}

}  // namespace

Weights FitWeights(const std::vector<FitSample>& samples, const Weights& prior_w, double l2) {
  const Vec prior = ToVec(prior_w);
  Vec w = prior.cwiseMax(0.0);
  l2 = std::max(l2, 1e-6);  // keeps the Hessian positive definite
  Vec g;
  Mat h;
  double f = Objective(samples, w, prior, l2, &g, &h);
  for (int iter = 0; iter < 100; ++iter) {
    // Free variables: off the bound, or pushed away from it by the gradient.
    std::array<bool, kFusionTermCount> free{};
    int n_free = 0;
    for (int t = 0; t < kFusionTermCount; ++t) {
      free[static_cast<std::size_t>(t)] = w(t) > 1e-12 || g(t) < 0.0;
      n_free += free[static_cast<std::size_t>(t)] ? 1 : 0;
    }
    if (n_free == 0) break;
    Eigen::MatrixXd hf(n_free, n_free);
    Eigen::VectorXd gf(n_free);
    for (int a = 0, ia = 0; a < kFusionTermCount; ++a) {
      if (!free[static_cast<std::size_t>(a)]) continue;
      gf(ia) = g(a);
      for (int b = 0, ib = 0; b < kFusionTermCount; ++b) {
        if (!free[static_cast<std::size_t>(b)]) continue;
        hf(ia, ib++) = h(a, b);
      }
      ++ia;
    }
    const Eigen::VectorXd df = hf.ldlt().solve(-gf);
    Vec d = Vec::Zero();
    for (int a = 0, ia = 0; a < kFusionTermCount; ++a) {
      if (free[static_cast<std::size_t>(a)]) d(a) = df(ia++);
    }
    // Backtracking along the projected path.
    double step = 1.0;
    bool moved = false;
    for (int k = 0; k < 40; ++k, step *= 0.5) {
      const Vec cand = (w + step * d).cwiseMax(0.0);
      const double fc = Objective(samples, cand, prior, l2, nullptr, nullptr);
      if (fc <= f + 1e-4 * g.dot(cand - w)) {
        moved = (cand - w).norm() > 1e-12;
        w = cand;
        const double previous = f;
        f = Objective(samples, w, prior, l2, &g, &h);
        if (previous - f < 1e-10) moved = false;
        break;
      }
    }
    if (!moved) break;
  }
  return ToWeights(w);
}

TemperatureFit FitTemperature(const std::vector<ModeDist>& logits, const std::vector<int>& labels,
                              const std::vector<double>& discrepancy) {
  TemperatureFit best;
  double best_loss = 1e300;
  for (int i = 0; i <= 40; ++i) {
    const double t0 = 0.05 * std::pow(100.0, i / 40.0);
    for (int j = 0; j <= 32; ++j) {
      const double slope = 0.25 * j;
      double loss = 0.0;
      for (std::size_t e = 0; e < logits.size(); ++e) {
        const ModeDist p = SoftmaxAt(logits[e], t0 * (1.0 + slope * discrepancy[e]));
        loss -= std::log(std::max(1e-12, p[labels[e]]));
      }
      if (loss < best_loss - 1e-12) {
        best_loss = loss;
        best = {t0, slope};
      }
    }
  }
  return best;
}

double LogLoss(const std::vector<ModeDist>& probs, const std::vector<int>& labels) {
  if (probs.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < probs.size(); ++i) sum -= std::log(std::max(1e-12, probs[i][labels[i]]));
  return sum / static_cast<double>(probs.size());
}

}  // namespace locomem::agent::local
