// The outcome of one `locomem eval` run: metadata, per-event records and
// the figures per condition. Plain values, no behaviour.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "locomem/eval/fold_figures.h"
#include "locomem/eval/record.h"
#include "locomem/eval/summary.h"

namespace locomem::eval {

struct RunMetadata {
  std::string dataset;  ///< path of the evaluated dataset
  int dataset_events = 0;
  std::string calibrated_from;  ///< --calibrate DIR, empty when none
  int calibration_events = 0;
  std::string backend;  ///< requested backend
  std::string target;   ///< HOST:PORT, empty when in-process
  bool guard_enabled = true;
  std::vector<std::string> conditions;  ///< requested, in run order
  bool interrupted = false;             ///< stopped by SIGINT before the end
  std::string started_at;               ///< UTC, ISO 8601
  double duration_s = 0.0;
};

struct EvalResult {
  RunMetadata meta;
  std::vector<EvalRecord> records;          ///< in run order
  std::vector<ConditionSummary> summaries;  ///< one per condition that ran
  std::vector<RefinementComparison> refinements;
  /// --folds: the cross-validation figures (summaries and refinements are
  /// then empty: a condition's records span several runs).
  std::optional<FoldsFigures> folds;
};

/// Computes summaries and comparisons from meta.conditions and records.
void ComputeFigures(EvalResult& result, const TransitionAllowed& allowed);

}  // namespace locomem::eval
