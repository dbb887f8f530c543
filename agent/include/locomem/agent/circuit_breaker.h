// A circuit breaker for calls to an unreliable dependency (the LLM server).
//
// closed    -> every call goes through; `failures` consecutive failures open it.
// open      -> calls are refused until `open_for` has passed since it opened.
// half-open -> after the cool-down exactly ONE call (the probe) goes through;
//              the others are refused while it runs. The probe's success
//              closes the breaker, its failure re-opens it for `open_for`.
// failures <= 0 disables the breaker (always closed, every call allowed).
//
// Callers take a permit with Acquire() before the call and report its outcome
// with Success() / Failure() (or Abandon() when the call was not made after
// all). Thread safety: internally locked; all methods may be called
// concurrently. The state-change listener runs outside the lock, on the
// thread whose call changed the state.
#pragma once

#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string_view>

namespace locomem::agent {

enum class BreakerState { kClosed, kOpen, kHalfOpen };
/// "closed", "open", "half_open".
std::string_view BreakerStateName(BreakerState s);

class CircuitBreaker {
 public:
  using Clock = std::chrono::steady_clock;
  /// Returns the current time; tests inject a manual clock.
  using TimeSource = std::function<Clock::time_point()>;
  using Listener = std::function<void(BreakerState)>;

  /// `now` empty = steady_clock::now.
  CircuitBreaker(int failures, std::chrono::milliseconds open_for, TimeSource now = {});

  struct Permit {
    bool allowed = false;
    bool probe = false;  ///< the single half-open trial call
    /// When refused: the state that refused it and, for kOpen, until when.
    BreakerState state = BreakerState::kClosed;
    Clock::time_point open_until{};
  };

  /// Takes a permit. In half-open the first caller gets the probe (allowed,
  /// probe = true); later callers are refused until the probe reports.
  Permit Acquire();
  /// True when Acquire() would allow a call now (no state change): for
  /// callers that only decide whether to schedule work.
  [[nodiscard]] bool WouldAllow() const;
  /// The call succeeded: closes the breaker and resets the failure count.
  void Success();
  /// The call failed: counts a consecutive failure (opens at the threshold);
  /// a failed probe re-opens at once.
  void Failure();
  /// A permit was taken but no call was made: frees the probe slot without
  /// counting anything.
  void Abandon(const Permit& permit);

  /// Current state (an open breaker whose cool-down ended reports half-open).
  [[nodiscard]] BreakerState state() const;
  [[nodiscard]] Clock::time_point open_until() const;
  [[nodiscard]] int consecutive_failures() const;
  /// Called with the new state on every transition (open -> half-open is
  /// reported by the Acquire() that finds the cool-down over). Set before use.
  void SetListener(Listener listener);

 private:
  BreakerState StateLocked(Clock::time_point now) const;
  /// The state to report when it differs from the last one reported (the
  /// open -> half-open change is noticed by the next Acquire()).
  std::optional<BreakerState> TakeChangeLocked(BreakerState now_state);
  void Notify(std::optional<BreakerState> change) const;

  const int failures_;
  const std::chrono::milliseconds open_for_;
  const TimeSource now_;
  Listener listener_;
  mutable std::mutex mu_;
  int consecutive_ = 0;
  bool open_ = false;  ///< opened and not yet closed by a successful probe
  Clock::time_point open_until_{};
  bool probe_in_flight_ = false;
  BreakerState reported_ = BreakerState::kClosed;
};

}  // namespace locomem::agent
