// One evaluated event under one condition: everything needed to recompute
// every figure (it is also one line of the --predictions JSONL file).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "locomem/eval/dataset.h"
#include "locomem/modes.h"

namespace locomem::eval {

struct EvalRecord {
  std::string id;
  std::string condition;  ///< "nomem", "stm", "stm+ltm"
  /// --folds only: the 1-based fold whose held-out block this event is in
  /// (0 outside a fold run), and which run of that fold ("cold" or
  /// "calibrated"; empty outside a fold run).
  int fold = 0;
  std::string run;
  double timestamp = 0.0;
  std::string command;
  CommandType command_type = CommandType::kClear;
  Mode true_mode = Mode::kLevelGround;
  std::optional<Mode> previous_true_mode;  ///< true mode of the preceding event (session order)
  /// Empty when the prediction failed (then `error` says why).
  std::optional<Mode> predicted_mode;
  std::optional<Mode> initial_mode;  ///< perception before refinement and guard
  double confidence = 0.0;
  double vagueness = 0.0;
  double discrepancy = 0.0;
  double importance = 0.0;
  double clarity = 0.0;
  double threshold = 0.0;
  bool refined = false;
  bool guard_override = false;
  std::optional<Mode> guard_original_mode;  ///< what the model said when the guard overrode it
  /// The answer asked the worker to confirm (the perception's flag or the
  /// guard's conservative answer).
  bool needs_confirmation = false;
  std::string backend;
  std::string fallback_reason;
  bool degraded = false;
  double latency_ms = 0.0;                               ///< measured by the evaluator around the whole call
  std::vector<std::pair<std::string, double>> stage_ms;  ///< per-stage timings reported by the pipeline
  std::string error;
  // --- cascade backend only (backend "cascade"; empty/false otherwise) ---
  std::optional<Mode> provisional_mode;  ///< the local answer (revision 0)
  bool llm_revised = false;              ///< the recorded answer is the LLM's revision
  bool llm_agreed = false;               ///< the LLM's model answer equalled the local one's
  bool revision_changed_mode = false;    ///< the revision's final mode differs from the provisional one
  std::string llm_skip;                  ///< why no LLM revision came (policy, budget, deadline, ...)

  [[nodiscard]] bool ok() const { return predicted_mode.has_value(); }
  [[nodiscard]] bool correct() const { return predicted_mode && *predicted_mode == true_mode; }
};

}  // namespace locomem::eval
