// Classification, calibration and latency metrics on plain vectors.
//
// Semantics follow scikit-learn so that anyone can recompute the figures:
//   - labels are integers; the label set of a computation is the sorted union
//     of the labels in y_true and y_pred (sklearn's unique_labels);
//   - per class: precision = tp/(tp+fp), recall = tp/(tp+fn),
//     f1 = 2*p*r/(p+r); a zero denominator gives 0 (zero_division=0), e.g. a
//     class that is never predicted has precision 0;
//   - "weighted" averages per-class values with weights = support (count in
//     y_true), so classes absent from y_true weigh nothing; "macro" is the
//     unweighted mean over the label set;
//   - empty inputs give all zeros.
// Calibration: Brier = mean((conf - correct)^2); ECE with 10 equal-width bins
// on [0, 1] (bin = min(floor(conf*10), 9)), sum over bins of
// |B|/n * |accuracy(B) - mean_conf(B)|.
// Percentiles: linear interpolation between closest ranks (numpy default).
//
// Thread safety: pure functions.
#pragma once

#include <map>
#include <vector>

#include "locomem/calibration_metrics.h"

namespace locomem::eval {

struct ClassScores {
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
  int support = 0;  ///< occurrences in y_true
};

struct AveragedScores {
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
};

struct ClassificationReport {
  std::map<int, ClassScores> per_class;  ///< over the label set (union of y_true and y_pred)
  AveragedScores weighted;
  AveragedScores macro;
  double accuracy = 0.0;
  int count = 0;
};

/// y_true and y_pred must have the same length (shorter one bounds it).
ClassificationReport Classify(const std::vector<int>& y_true, const std::vector<int>& y_pred);

/// counts[t][p] for labels 0..num_labels-1; labels outside are ignored.
std::vector<std::vector<int>> ConfusionMatrix(const std::vector<int>& y_true, const std::vector<int>& y_pred,
                                              int num_labels);

/// The calibration figures (locomem/calibration_metrics.h), shared with the fusion fit.
using ::locomem::BrierScore;
using ::locomem::ExpectedCalibrationError;

/// q in [0, 100]; 0 for an empty input.
double Percentile(std::vector<double> values, double q);
double Mean(const std::vector<double>& values);

}  // namespace locomem::eval
