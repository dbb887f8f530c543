// Which events the prediction logic takes, and which it sheds.
//
// Each admitted event gets a latest start: its deadline, capped by the
// decision budget after its admission. An event is shed (RESOURCE_EXHAUSTED,
// "retry later") instead of queued when
//  * its session already has `max_queued_per_session` events waiting,
//  * its principal already has `max_outstanding_per_principal` events
//    admitted and not finished (one tenant cannot fill the queue), or
//  * with OverloadAction::kShed or kFastPath and a budget: the queue ahead of
//    it, at the recent average run time, would make it start after its
//    latest start (answered at once: Overloaded, REST 503), or it did start
//    after it (answered when its turn came, without running).
// Caps answer RESOURCE_EXHAUSTED without a reason (REST 429: the caller sent
// too much); a missed budget is Overloaded (the server is behind).
// With OverloadAction::kQueue such events wait; readiness (Late()) says so.
// The speech stage has its own instance (stage "the spoken command").
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/prediction/admission_ledger.h"
#include "locomem/status.h"

namespace locomem::prediction {

/// What happens to an event that cannot start within its decision budget:
/// it is refused at once (kShed), answered at once by the NoMem fast path
/// when a fast-path slot is free and refused otherwise (kFastPath; the
/// admission sheds it like kShed and the caller decides), or queued anyway
/// (kQueue).
enum class OverloadAction { kShed, kFastPath, kQueue };
/// "shed" / "fast_path" / "queue" (config values).
std::string_view OverloadActionName(OverloadAction action);
/// Parses a config value; nullopt when unknown.
std::optional<OverloadAction> OverloadActionFromName(std::string_view name);

/// Why an event was shed (metric label values: ShedReasonName).
enum class ShedReason {
  kWouldStartLate,  ///< the queue ahead would make it start past its budget
  kStartedLate,     ///< its turn came past its budget
  kSessionCap,      ///< server.max_queued_per_session
  kPrincipalCap,    ///< server.max_outstanding_per_principal
  kStreamCap,       ///< server.stream_max_outstanding_events
  kQueueFull,       ///< server.max_pending
  kSpeechBusy,      ///< speech recognition could not start within the budget
};
std::string_view ShedReasonName(ShedReason reason);

class AdmissionControl {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    std::chrono::milliseconds decision_budget{0};  ///< 0 = the deadline alone
    OverloadAction overload = OverloadAction::kShed;
    std::size_t max_queued_per_session = 256;
    std::size_t max_outstanding_per_principal = 768;
    int workers = 1;  ///< the executor's, for the wait estimate
    /// The run time assumed until an event has finished (a burst at start
    /// would otherwise be estimated to wait nothing).
    std::chrono::microseconds initial_run_estimate{5000};
    /// What the messages call the waiting work, e.g. "the event".
    std::string stage = "the event";
    /// The reason reported when the budget would be (or was) missed.
    ShedReason late_reason = ShedReason::kWouldStartLate;
    /// The config key of the budget, for the messages.
    std::string budget_key = "server.decision_budget_ms";
    /// The budget covers the run too (the latest start leaves room for it);
    /// false: the budget is the longest wait for the start (the speech stage's).
    bool budget_includes_run = true;
  };
  /// An admitted event.
  struct Ticket {
    AdmissionLedger::Entry entry;
    Clock::time_point start_by;
    Clock::time_point admitted_at;
    Clock::duration estimated_wait{0};  ///< the raw estimate, before the correction
    std::string principal;              ///< "" = not counted
    bool waiting = true;                ///< still in the ledger
  };
  /// What is known about the queue when an event arrives.
  struct Queue {
    std::size_t pending = 0;         ///< events admitted and not finished, all sessions
    std::size_t session_queued = 0;  ///< events of its session waiting
  };

  explicit AdmissionControl(Options options) : options_(options) {}

  /// Admits an event (deadline `deadline`, caller `principal`, "" = none) or
  /// sheds it: RESOURCE_EXHAUSTED naming the cap or the budget; `*reason`
  /// (optional) receives why. `spent` is the part of the budget the event
  /// used before it arrived (arrival_lateness.h). With a budget, the latest
  /// start leaves room for the event's run at the recent average, so that
  /// arrival, wait and run together fit in the budget.
  Result<Ticket> Admit(Clock::time_point deadline, const std::string& principal, const Queue& queue,
                       ShedReason* reason = nullptr,
                       std::chrono::microseconds spent = std::chrono::microseconds(0));
  /// The event's turn came at `now`: RESOURCE_EXHAUSTED when it is past its
  /// latest start and late events are shed; it leaves the ledger either way.
  Status Start(Ticket& ticket, Clock::time_point now);
  /// The event finished (or was refused after Admit); `run_seconds` >= 0
  /// feeds the run-time average.
  void Finish(Ticket& ticket, double run_seconds);

  /// True while an admitted event waits past its latest start.
  [[nodiscard]] bool Late(Clock::time_point now) const { return ledger_.Late(now); }
  [[nodiscard]] const Options& options() const { return options_; }

 private:
  /// The factor applied to the raw wait estimate: the recent mean of
  /// actual / estimated waits plus three mean deviations, so that an event
  /// admitted at the edge of its budget still starts in time.
  [[nodiscard]] double WaitCorrection() const;
  void LearnWait(const Ticket& ticket, Clock::time_point started);

  const Options options_;
  AdmissionLedger ledger_;
  std::atomic<double> average_run_seconds_{0.0};
  mutable std::mutex wait_mu_;
  double wait_ratio_ = 1.0;      // guarded by wait_mu_
  double wait_deviation_ = 0.0;  // guarded by wait_mu_
  std::mutex mu_;
  std::map<std::string, std::size_t, std::less<>> outstanding_;  // per principal; guarded by mu_
};

}  // namespace locomem::prediction
