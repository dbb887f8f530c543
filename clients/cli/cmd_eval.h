// Pieces of `locomem eval` shared by the single replay (cmd_eval.cc) and the
// time-ordered cross-validation (cmd_eval_folds.cc).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "locomem/agent/agent_config.h"
#include "locomem/agent/safety_guard.h"
#include "locomem/eval/dataset.h"
#include "locomem/eval/predictor.h"
#include "locomem/eval/result.h"
#include "locomem/eval/runner.h"
#include "locomem/signal_watcher.h"

namespace locomem::cli {

/// Exit status of a usage error (a bad flag value or combination), as the
/// other subcommands; 1 is a failure of the run itself, 130 an interrupt.
inline constexpr int kUsageError = 2;

struct EvalArgs {
  std::string data;
  std::string calibrate;
  std::string audio_dir;  ///< --audio-dir: utterances named <event id>.wav|.opus|.ogg
  std::string conditions = "nomem,stm,stm+ltm";
  std::string backend = "local";
  bool no_guard = false;
  bool no_site_model = false;  ///< calibration imports the walk only (no fusion model fitted)
  std::string target;
  std::string token;
  std::string config;
  std::string json;
  std::string predictions;
  std::string report;
  std::string work_dir;
  bool quiet = false;
  std::string folds;  ///< --folds K as typed (checked before the run)
  bool folds_given = false;
  std::string folds_mode = "others";
  bool folds_mode_given = false;
};

/// What a run of `locomem eval` has once its arguments are checked.
struct EvalContext {
  const EvalArgs& args;
  const SignalWatcher& interrupt;
  const eval::Dataset& dataset;
  const agent::AgentConfig& agent;
  const agent::SafetyGuard& guard;
  std::vector<std::string> conditions;
};

/// K of --folds once checked (0 when --folds is not given).
int FoldCount(const EvalArgs& a);

/// --work-dir, or a fresh directory under the system temp directory.
std::filesystem::path EvalWorkDir(const EvalArgs& a);
/// Removes `work_dir` unless it is the user's --work-dir.
void RemoveTempWorkDir(const EvalArgs& a, const std::filesystem::path& work_dir);

/// Prints "locomem eval: <status>" on stderr; returns 1.
int ReportFailure(const Status& s);

/// A random 8-hex-digit id (distinguishes the service sessions and
/// namespaces of concurrent runs).
std::string RunId();

/// The in-process predictor (SQLite files under work_dir) or, with
/// --target, the service predictor (sessions and namespaces named after
/// run_id); calibrated from `calibrate_dir` when it is not empty.
Result<std::unique_ptr<eval::EventPredictor>> MakeEvalPredictor(const EvalContext& ctx,
                                                                const std::string& calibrate_dir,
                                                                const std::string& run_id,
                                                                const std::filesystem::path& work_dir);

/// The progress bar on stderr (one line per 10 % when stderr is not a
/// terminal); does nothing with --quiet.
std::function<void(const eval::Progress&)> MakeProgressPrinter(bool quiet);

/// Writes --json and --predictions (and --report when given); returns 0 or
/// 1 after reporting the first failure.
int WriteEvalOutputs(const EvalArgs& a, const eval::EvalResult& result);

/// `locomem eval --folds K` (cmd_eval_folds.cc); `result.meta` is filled by
/// the caller. Returns the exit status.
int RunEvalFolds(const EvalContext& ctx, eval::EvalResult& result);

}  // namespace locomem::cli
