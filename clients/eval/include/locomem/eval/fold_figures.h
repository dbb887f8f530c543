// The figures of a time-ordered cross-validation (`locomem eval --folds K`),
// computed from the records of RunFolds: per fold and run (cold /
// calibrated) and condition, and aggregated over folds as mean and sample
// standard deviation plus the pooled figure (all held-out predictions of all
// folds concatenated, metrics computed once).
//
// Thread safety: plain values and pure functions.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "locomem/eval/dataset.h"
#include "locomem/eval/folds.h"
#include "locomem/eval/summary.h"

namespace locomem::eval {

/// Mean and sample standard deviation (n - 1 denominator; 0 for one value)
/// of a figure over the folds where it is defined.
struct Spread {
  double mean = 0.0;
  double sd = 0.0;
  int folds = 0;  ///< values averaged
};
Spread SpreadOf(const std::vector<double>& values);

/// Where a block lies in the recording.
struct FoldBlockInfo {
  int fold = 0;  ///< 1-based
  FoldBlock block;
  std::string first_id, last_id;
  double first_start = 0.0, last_start = 0.0;  ///< seconds
};

/// One run of one fold: a summary per condition replayed.
struct FoldRunFigures {
  FoldRunInfo info;
  std::vector<ConditionSummary> conditions;
};

/// One condition of one run kind over the folds. Folds whose run evaluated
/// nothing (every prediction failed) are left out of the spreads.
struct FoldAggregate {
  std::string condition;
  std::vector<int> folds;  ///< 1-based folds that contributed
  Spread accuracy, weighted_f1, brier, ece, unsafe_transitions;
  /// Over the folds where the command type has events.
  std::array<Spread, kCommandTypeCount> f1_by_type{}, accuracy_by_type{};
  ConditionSummary pooled;  ///< every held-out prediction of those folds at once
};

struct FoldsFigures {
  FoldPlan plan;
  int events = 0;
  std::vector<FoldBlockInfo> blocks;
  std::vector<std::string> conditions;              ///< requested, in run order
  std::vector<std::string> calibrated_equals_cold;  ///< requested conditions that never read LTM
  std::vector<FoldRunFigures> runs;                 ///< in run order
  std::vector<FoldAggregate> cold;                  ///< one per requested condition
  std::vector<FoldAggregate> calibrated;            ///< one per condition that reads LTM
  /// Cold figures over the folds that have a calibrated run (all folds in
  /// mode "others", folds 2..K in "forward"): the fair comparison.
  std::vector<FoldAggregate> cold_on_calibrated_folds;
};

FoldsFigures SummarizeFolds(const Dataset& dataset, const FoldPlan& plan,
                            const std::vector<std::string>& conditions, const FoldsRunOutput& run,
                            const TransitionAllowed& allowed);

/// The readable table printed on stdout: blocks, per fold figures, aggregates.
std::string FormatFoldsTable(const FoldsFigures& f);

}  // namespace locomem::eval
