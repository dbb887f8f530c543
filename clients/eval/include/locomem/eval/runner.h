// Replays a dataset, in time order, as one worker session per condition.
//
// Stopping: the runner polls `stop` between events (the CLI sets it from its
// SIGINT handler); the event in flight finishes, the condition's session is
// ended, and the result holds everything done so far with interrupted=true.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "locomem/eval/dataset.h"
#include "locomem/eval/predictor.h"
#include "locomem/eval/record.h"
#include "locomem/status.h"

namespace locomem::eval {

struct Progress {
  std::string label;  ///< RunOptions::label (e.g. "fold 2/4 cold"), may be empty
  std::string condition;
  int condition_index = 0;  ///< 0-based
  int condition_count = 0;
  int done = 0;  ///< events finished in this condition
  int total = 0;
  int correct = 0;
  int errors = 0;
};

struct RunOptions {
  std::vector<std::string> conditions = {"nomem", "stm", "stm+ltm"};
  std::string label;                        ///< copied into every Progress (names the run being replayed)
  const std::atomic<bool>* stop = nullptr;  ///< not owned; may be null
  std::function<void(const Progress&)> on_progress;  ///< called after every event
  /// A condition is abandoned (its error returned) when this many events in
  /// a row failed from its start: the predictor does not work at all.
  int max_leading_failures = 5;
};

struct RunOutput {
  std::vector<EvalRecord> records;
  bool interrupted = false;
};

/// Runs every condition in order. Individual failed events are recorded
/// (record.error) and the run continues; see max_leading_failures.
Result<RunOutput> RunEval(const Dataset& dataset, EventPredictor& predictor, const RunOptions& options);

/// Draws "[#####.....] 2/3 stm 12/40 acc 0.830" for a terminal line, with the
/// label first when there is one ("[#####.....] fold 2/4 cold 2/3 stm ...").
std::string FormatProgress(const Progress& p, int width = 30);

}  // namespace locomem::eval
