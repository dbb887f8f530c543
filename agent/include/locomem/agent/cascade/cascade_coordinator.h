// The `cascade` backend (docs/CASCADE.md): local fast path first, LLM
// refinement behind it.
//
// Per event:
//  1. the pending record of the session's previous event is committed to
//     memory (CommitPolicy decides whether that is its LLM revision or its
//     provisional answer; kMaxRevisionAge may wait for the revision);
//  2. the pipeline runs with the local backend (its own backend) and deferred
//     storing: the provisional answer, safety guard applied, memory calls
//     bounded by `local_deadline`;
//  3. per LlmPolicy, load control (queue, concurrency cap, daily budget,
//     circuit breaker) an LLM job is scheduled: the same pipeline re-predicts
//     the event with the LLM backend from exactly the same inputs
//     (RequestOptions::replay; guard applied again); its answer is the
//     revision;
//  4. memory keeps ONE record per event: the revision when it arrived in
//     time (CommitPolicy), otherwise the provisional answer; later events of
//     the session see that record.
//
// Delivery contract (CascadeListener): on_provisional is called exactly once,
// inside Predict, before anything else about the event; when the provisional
// answer has revision_pending, on_revision is called exactly once later -
// with the LLM's answer, or (from_llm == false) with the provisional answer
// repeated and the reason no LLM answer came (queue shedding, deadline, LLM
// error, shutdown). Revisions of one session are delivered in event order.
// on_revision runs on an internal LLM worker thread, or on the thread of a
// call that resolved the event (a later Predict that shed it from the queue,
// EndSession, Shutdown); it must not block for long nor call back into the
// coordinator.
//
// Thread safety: all methods may be called concurrently, except that the
// events of one session must be submitted one after another, in capture-time
// order (the prediction service serialises per session). Ownership: shares
// the pipeline and the LLM backend; the observer is borrowed and must outlive
// the coordinator.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/agent/cascade/cascade_config.h"
#include "locomem/agent/pipeline.h"
#include "locomem/memory/memory_backend.h"

namespace locomem::agent::cascade {

/// Why an event got no LLM answer. A bounded set (metric label values).
enum class SkipReason : int {
  kPolicy = 0,   ///< the policy did not ask for the LLM (e.g. a clear event)
  kNoLlm,        ///< no LLM backend configured
  kQueueFull,    ///< shed by load control (new routine event, or evicted by a safety-critical one)
  kBudget,       ///< the daily token budget is spent
  kDeadline,     ///< the LLM job's deadline expired (queued too long, or the call timed out)
  kCircuitOpen,  ///< too many consecutive LLM failures; calls paused
  kLlmError,     ///< the LLM call failed
  kShutdown,     ///< the coordinator shut down before the job ran
};
inline constexpr int kSkipReasonCount = 8;
std::string_view SkipReasonName(SkipReason r);  // "policy", "no_llm", "queue_full", ...

/// The first answer to an event (revision 0).
struct ProvisionalAnswer {
  PredictionResult result;         ///< the local backend's answer, guard applied
  bool revision_pending = false;   ///< exactly one Revision will follow
  std::optional<SkipReason> skip;  ///< why none follows (revision_pending == false)
  bool safety_critical = false;    ///< the event counts as safety-critical for load shedding
  double latency_ms = 0.0;         ///< Predict start to provisional answer
  bool within_deadline = true;     ///< latency_ms <= local_deadline
};

/// The answer that follows a provisional one (revision 1).
struct Revision {
  std::string event_id;
  std::string session_id;
  std::uint32_t revision = 1;
  /// The LLM's answer (guard applied), or the provisional answer again when
  /// from_llm is false.
  PredictionResult result;
  bool from_llm = false;
  std::optional<SkipReason> skip;  ///< set when from_llm is false
  std::string error;               ///< the LLM failure, when there was one
  Mode provisional_mode = Mode::kLevelGround;
  bool mode_changed = false;  ///< result.final.mode != the provisional final mode
  bool agreed = false;        ///< the LLM's model answer (before the guard) equals the local one's
  bool remembered = false;    ///< memory holds this revision (otherwise the provisional answer)
  std::string note;           ///< what changed and why, for people
  std::int64_t tokens = 0;    ///< LLM tokens spent on this event
  double latency_ms = 0.0;    ///< provisional answer to this revision
};

struct CascadeListener {
  std::function<void(const ProvisionalAnswer&)> on_provisional;  ///< optional
  std::function<void(const Revision&)> on_revision;              ///< optional
};

/// The unary answer: the provisional one, or the LLM's when waited for.
struct UnaryAnswer {
  PredictionResult result;
  std::uint32_t revision = 0;  ///< 0 = local answer, 1 = the LLM's revision
  /// True when the LLM still runs behind the returned local answer (memory
  /// may get its revision per CommitPolicy).
  bool revision_pending = false;
  std::string revision_note;  ///< the revision's note, or why the local answer is returned
  double provisional_latency_ms = 0.0;
  Mode provisional_mode = Mode::kLevelGround;  ///< the local answer's final mode
  std::optional<SkipReason> skip;              ///< set when no LLM answer was scheduled or came
  /// The delivered revision when it came before the caller's deadline
  /// (wait_for_llm), including agreement and mode-change flags.
  std::optional<Revision> delivered;
};

/// Metrics hooks (the service exports them). Called from any thread, outside
/// the coordinator's locks; implementations must be thread-safe and fast.
class CascadeObserver {
 public:
  virtual ~CascadeObserver() = default;
  virtual void OnProvisional(const ProvisionalAnswer& /*answer*/) {}
  virtual void OnRevision(const Revision& /*revision*/) {}
  virtual void OnSkip(SkipReason /*reason*/) {}
  virtual void OnTokens(std::int64_t /*tokens*/) {}
  virtual void OnQueue(int /*queued*/, int /*running*/) {}
};

/// Counters since construction (a consistent snapshot).
struct CascadeStats {
  std::int64_t events = 0;                             ///< provisional answers given
  std::int64_t provisional_over_deadline = 0;          ///< slower than local_deadline
  std::int64_t llm_scheduled = 0;                      ///< jobs admitted to the queue
  std::int64_t llm_calls = 0;                          ///< jobs that called the LLM
  std::int64_t revisions = 0;                          ///< LLM answers (from_llm)
  std::int64_t agreements = 0;                         ///< LLM answers agreeing with the local model
  std::int64_t mode_changes = 0;                       ///< LLM answers that changed the final mode
  std::int64_t remembered = 0;                         ///< LLM answers memory kept
  std::int64_t late = 0;                               ///< LLM answers too late for memory
  std::int64_t commit_errors = 0;                      ///< memory writes that failed (logged)
  std::array<std::int64_t, kSkipReasonCount> skips{};  ///< by SkipReason
  std::int64_t tokens_total = 0;
  std::int64_t tokens_today = 0;  ///< current UTC day
  int queued = 0;
  int running = 0;
  [[nodiscard]] std::int64_t skipped(SkipReason r) const { return skips[static_cast<std::size_t>(r)]; }
};

class CascadeCoordinator {
 public:
  /// `pipeline`'s own backend is the local (fast) one. `llm` may be null
  /// (every event then skips with kNoLlm). Starts max_concurrent_llm worker
  /// threads. `cfg` must pass ValidateCascadeConfig.
  CascadeCoordinator(CascadeConfig cfg, std::shared_ptr<Pipeline> pipeline,
                     std::shared_ptr<PerceptionBackend> llm, CascadeObserver* observer = nullptr);
  /// Shutdown().
  ~CascadeCoordinator();
  CascadeCoordinator(const CascadeCoordinator&) = delete;
  CascadeCoordinator& operator=(const CascadeCoordinator&) = delete;

  /// The streaming form (see the delivery contract above). `opts` carries the
  /// request's overrides and the caller's deadline; deferral and the local
  /// deadline are the coordinator's. Errors of the local run are returned
  /// (and no listener is called); UNAVAILABLE after Shutdown().
  Result<ProvisionalAnswer> Predict(Event event, const RequestOptions& opts = {},
                                    CascadeListener listener = {});

  /// The unary form. wait_for_llm == false: the local answer at once.
  /// wait_for_llm == true: waits for the revision until opts.deadline (or
  /// llm_deadline when unset) and returns the LLM's answer, or the local
  /// answer when the LLM is skipped, fails, or the deadline expires first.
  Result<UnaryAnswer> PredictUnary(Event event, const RequestOptions& opts, bool wait_for_llm);

  /// Commits the session's pending event (its revision if already there,
  /// else its provisional answer; a later revision is still delivered but not
  /// remembered) and forgets the session's counters and token total.
  void EndSession(const std::string& session_id);

  /// Waits until no LLM job is queued or running and every revision was
  /// delivered, or `timeout` passes. Returns whether it became idle.
  bool WaitIdle(std::chrono::milliseconds timeout);

  /// Stops accepting events; queued jobs are resolved with kShutdown, running
  /// calls finish; joins the workers. Idempotent.
  void Shutdown();

  [[nodiscard]] CascadeStats stats() const;
  /// LLM tokens spent on the session's events (0 for an unknown session).
  [[nodiscard]] std::int64_t session_tokens(const std::string& session_id) const;
  [[nodiscard]] const CascadeConfig& config() const;
  [[nodiscard]] Pipeline& pipeline();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace locomem::agent::cascade
