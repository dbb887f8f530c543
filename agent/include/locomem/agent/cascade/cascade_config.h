// Configuration of the `cascade` backend (docs/CASCADE.md): every event is
// answered first by the local backend (provisional answer), and the LLM
// (openai backend) revises it behind that according to a policy, under load
// control (concurrency cap, bounded queue, daily token budget, circuit
// breaker).
//
// Parsed from the `cascade:` mapping of the agent config (unknown keys
// rejected). Plain values; thread safety is that of a struct.
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/config/section.h"
#include "locomem/status.h"

namespace locomem::agent::cascade {

/// When the LLM is asked to revise an event.
enum class LlmPolicy {
  kAlways,           ///< every event
  kWhenUnclear,      ///< the local answer's clarity <= the session's threshold (default)
  kSafetyModesOnly,  ///< the local answer (or what the guard replaced) is a safety-critical mode
};
std::string_view LlmPolicyName(LlmPolicy p);  // "always", "when_unclear", "safety_modes_only"

/// Which record memory keeps for an event (always exactly one).
enum class CommitPolicy {
  /// The revision is remembered when it arrives before the session's next
  /// event is processed; the next event never waits for the LLM.
  kBeforeNextEvent,
  /// The revision is remembered when it arrives within `max_revision_age`
  /// of the provisional answer; the session's next event waits for it at most
  /// until then (so it sees the revised STM).
  kMaxRevisionAge,
};

struct CascadeConfig {
  LlmPolicy policy = LlmPolicy::kWhenUnclear;
  /// Budget of the provisional (local) answer, end to end at the service:
  /// memory calls of the local run use it as their deadline (a slower memory
  /// degrades the answer to NoMem rather than delaying it).
  std::chrono::milliseconds local_deadline{50};
  /// Deadline of one LLM revision from the moment it is scheduled (queue
  /// wait included). An expired job is skipped with reason "deadline".
  std::chrono::milliseconds llm_deadline{30000};
  CommitPolicy commit = CommitPolicy::kBeforeNextEvent;
  std::chrono::milliseconds max_revision_age{5000};  ///< kMaxRevisionAge
  /// Load control: LLM calls running at once, and jobs waiting behind them.
  int max_concurrent_llm = 2;
  int max_queue = 8;
  /// Tokens per UTC day over all sessions; 0 = no budget. Once spent, no LLM
  /// call is started until the day changes (skip reason "budget").
  std::int64_t daily_token_budget = 0;
  /// After this many consecutive LLM failures the circuit opens for
  /// `circuit_open_for` (skip reason "circuit_open"); 0 disables it.
  int circuit_failures = 5;
  std::chrono::milliseconds circuit_open_for{30000};
};

/// INVALID_ARGUMENT naming the field (negative durations, caps < 1, ...).
Status ValidateCascadeConfig(const CascadeConfig& cfg);

/// Parses the `cascade:` mapping:
///   policy: when_unclear          # always | when_unclear | safety_modes_only
///   local_deadline_ms: 50
///   llm_deadline_ms: 30000
///   commit: before_next_event     # before_next_event | max_revision_age
///   max_revision_age_ms: 5000
///   max_concurrent_llm: 2
///   max_queue: 8
///   daily_token_budget: 0
///   circuit_failures: 5
///   circuit_open_ms: 30000
/// An absent section leaves `cfg` unchanged. INVALID_ARGUMENT in the config
/// format (config/section.h) naming the dotted key.
Status ParseCascadeSection(const config::Section& section, CascadeConfig& cfg);
/// The same for a standalone `cascade:` mapping (keys reported as cascade.*).
Status ReadCascadeConfig(const YAML::Node& node, CascadeConfig& cfg);

}  // namespace locomem::agent::cascade
