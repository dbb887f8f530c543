// Time-ordered cross-validation (`locomem eval --folds K`).
//
// The recording, in time order, is cut into K blocks of consecutive events
// (block b, 0-based, holds events [floor(b*n/K), floor((b+1)*n/K)), so sizes
// differ by at most one). For each block:
//   - cold: the block alone is replayed as a fresh session from empty memory
//     under every requested condition;
//   - calibrated: a fresh LTM is given the calibration blocks as confirmed
//     events (the --calibrate mechanism, from a dataset directory written for
//     the purpose) and the block is replayed under STM+LTM. The calibration
//     blocks are the K-1 others (mode "others") or the blocks before it (mode
//     "forward"; the first block then has no calibrated run). NoMem and
//     STMOnly never read LTM, so their calibrated figure is their cold one and
//     they are not re-run.
//
// Thread safety: plain values and functions; RunFolds drives the predictors
// it creates from the calling thread.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/eval/dataset.h"
#include "locomem/eval/predictor.h"
#include "locomem/eval/record.h"
#include "locomem/eval/runner.h"
#include "locomem/status.h"

namespace locomem::eval {

enum class FoldsMode { kOthers, kForward };
/// "others" or "forward".
std::string_view FoldsModeName(FoldsMode m);
std::optional<FoldsMode> FoldsModeFromName(std::string_view name);

/// Run names recorded on EvalRecord::run.
inline constexpr std::string_view kColdRun = "cold";
inline constexpr std::string_view kCalibratedRun = "calibrated";

/// Whether a condition reads LTM (only those get a calibrated run).
bool ConditionReadsLtm(std::string_view condition);

/// Events [begin, end) of the time-ordered dataset.
struct FoldBlock {
  std::size_t begin = 0;
  std::size_t end = 0;
  [[nodiscard]] std::size_t size() const { return end - begin; }
};

struct FoldPlan {
  int k = 0;
  FoldsMode mode = FoldsMode::kOthers;
  std::vector<FoldBlock> blocks;  ///< k blocks, in time order, covering every event once

  /// The 0-based blocks whose events calibrate block `b` (empty: no
  /// calibrated run, the first block in forward mode).
  [[nodiscard]] std::vector<int> CalibrationBlocks(int b) const;
};

/// INVALID_ARGUMENT when k < 2 or k > events.
Result<FoldPlan> PlanFolds(std::size_t events, int k, FoldsMode mode);

/// The events of `blocks` (time order kept) as a dataset sharing ds's images.
Dataset SubsetDataset(const Dataset& ds, const std::vector<FoldBlock>& blocks);

/// Writes the events of `blocks` as a dataset directory: dir/data.json holds
/// their entries of ds.dir/data.json unchanged, in time order, and
/// dir/images/<id>.jpg links to (or, where links fail, copies) the image.
Status WriteDatasetSubset(const Dataset& ds, const std::vector<FoldBlock>& blocks,
                          const std::filesystem::path& dir);

/// What one fold run needs from its predictor.
struct FoldRunSpec {
  int fold = 0;                         ///< 1-based
  std::string run;                      ///< "cold" or "calibrated"
  std::filesystem::path calibrate_dir;  ///< the calibration blocks; empty for cold runs
};
/// Builds a fresh predictor for one fold run (its own sessions, namespaces
/// and memory; calibrated from spec.calibrate_dir when that is set).
using PredictorFactory = std::function<Result<std::unique_ptr<EventPredictor>>(const FoldRunSpec&)>;

struct FoldsRunOptions {
  FoldPlan plan;
  std::vector<std::string> conditions = {"nomem", "stm", "stm+ltm"};
  /// Calibration datasets are written here (fold-<b>-calibration/), and
  /// removed after their run unless keep_calibration_dirs.
  std::filesystem::path work_dir;
  bool keep_calibration_dirs = false;
  const std::atomic<bool>* stop = nullptr;           ///< not owned; may be null
  std::function<void(const Progress&)> on_progress;  ///< labelled "fold i/K cold|calibrated"
  int max_leading_failures = 5;
};

/// One fold run that was started.
struct FoldRunInfo {
  int fold = 0;  ///< 1-based
  std::string run;
  std::vector<std::string> conditions;  ///< the conditions replayed in this run
  std::vector<int> calibration_blocks;  ///< 1-based; empty for cold runs
  int calibration_events = 0;           ///< as reported by the predictor
  double duration_s = 0.0;              ///< wall time of the run, calibration included
};

struct FoldsRunOutput {
  std::vector<EvalRecord> records;  ///< every run, in run order, with fold and run set
  std::vector<FoldRunInfo> runs;
  bool interrupted = false;
};

/// Runs fold 1 cold, fold 1 calibrated, fold 2 cold, ... An error of one
/// run (a predictor that cannot be built, a condition abandoned by RunEval)
/// ends the whole evaluation with that error, naming the fold and run.
Result<FoldsRunOutput> RunFolds(const Dataset& dataset, const FoldsRunOptions& options,
                                const PredictorFactory& make_predictor);

}  // namespace locomem::eval
