// Every figure of one condition (docs/METHOD.md, Metrics), computed from records,
// and the comparisons across conditions.
//
// Failed predictions (record.error set) are counted in `errors` and left out
// of every metric. Thread safety: pure functions over values.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "locomem/eval/metrics.h"
#include "locomem/eval/record.h"

namespace locomem::eval {

/// Whether `to` may follow `from` (the safety guard's transition table).
using TransitionAllowed = std::function<bool(Mode from, Mode to)>;

using Matrix = std::vector<std::vector<int>>;  ///< [true][predicted], ModeIndex order

struct CommandTypeFigures {
  int support = 0;
  /// Weighted scores within the command type; nullopt when support == 0.
  std::optional<AveragedScores> weighted;
  std::optional<double> accuracy;
  Matrix confusion;
};

struct ScoreMeans {
  int count = 0;
  double confidence = 0.0;
  double vagueness = 0.0;
  double discrepancy = 0.0;
  double clarity = 0.0;
};

struct RefinedFigures {
  int count = 0;
  int correct = 0;
  int incorrect = 0;
  int initial_correct = 0;  ///< perception was already right before refinement
  int fixed = 0;            ///< initial wrong -> final right
  int broken = 0;           ///< initial right -> final wrong
};

struct GuardFigures {
  int overrides = 0;
  int fixed = 0;   ///< model wrong, guard's substitute right
  int broken = 0;  ///< model right, guard's substitute wrong
};

/// Answers that asked for confirmation, and the confident mistakes.
struct ConfirmationFigures {
  int flagged = 0;          ///< answers with needs_confirmation
  int wrong = 0;            ///< wrong answers
  int wrong_flagged = 0;    ///< of `wrong`: with needs_confirmation
  int wrong_confident = 0;  ///< of `wrong`: given with p >= 0.9
};

/// The cascade backend: the provisional (local) answers against the final
/// ones. Zero everywhere for other backends.
struct CascadeFigures {
  int events = 0;        ///< records with a provisional answer
  int revised = 0;       ///< final answer is an LLM revision
  int agreed = 0;        ///< of `revised`: the LLM agreed with the local model
  int changed_mode = 0;  ///< of `revised`: the final mode changed
  int provisional_correct = 0;
  int final_correct = 0;
  int fixed = 0;                     ///< provisional wrong -> revision right
  int broken = 0;                    ///< provisional right -> revision wrong
  std::map<std::string, int> skips;  ///< no revision, by reason
};

struct LatencyFigures {
  int count = 0;
  double mean = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
};

struct ConditionSummary {
  std::string condition;
  int events = 0;  ///< records seen (including errors)
  int errors = 0;
  int evaluated = 0;
  double accuracy = 0.0;
  AveragedScores weighted;
  AveragedScores macro;
  /// All 12 modes (ModeIndex order). Modes in neither y_true nor y_pred have
  /// support 0 and zeros, and are left out of the macro average.
  std::array<ClassScores, kModeCount> per_class{};
  double brier = 0.0;
  double ece = 0.0;
  std::array<CommandTypeFigures, kCommandTypeCount> by_command_type;
  Matrix confusion;
  RefinedFigures refined;
  GuardFigures guard;
  ConfirmationFigures confirmation;
  int unsafe_transitions = 0;  ///< predicted mode not allowed after the true previous mode
  int transitions_checked = 0;
  ScoreMeans means_correct;
  ScoreMeans means_incorrect;
  std::map<std::string, LatencyFigures> latency_ms;  ///< per stage, plus "client_total"
  CascadeFigures cascade;
};

ConditionSummary Summarize(const std::string& condition, const std::vector<EvalRecord>& records,
                           const TransitionAllowed& allowed);

/// For the events refined under `refined_in`: how many were correct under
/// each condition (paper: 48 refined in STM+LTM, 39 correct; 17 under NoMem).
struct RefinementComparison {
  std::string refined_in;
  int count = 0;
  std::map<std::string, int> correct_by_condition;
  std::map<std::string, int> present_by_condition;  ///< events also evaluated there
};

/// One comparison per condition that refined anything.
std::vector<RefinementComparison> CompareRefinements(const std::vector<EvalRecord>& records,
                                                     const std::vector<std::string>& conditions);

}  // namespace locomem::eval
