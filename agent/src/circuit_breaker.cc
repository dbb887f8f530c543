// Closed / open / half-open circuit breaker (see circuit_breaker.h).
#include "locomem/agent/circuit_breaker.h"

#include <optional>
#include <utility>

namespace locomem::agent {

std::string_view BreakerStateName(BreakerState s) {
  switch (s) {
    case BreakerState::kClosed:
      return "closed";
    case BreakerState::kOpen:
      return "open";
    case BreakerState::kHalfOpen:
      return "half_open";
  }
  return "closed";
}

CircuitBreaker::CircuitBreaker(int failures, std::chrono::milliseconds open_for, TimeSource now)
    : failures_(failures),
      open_for_(open_for),
      now_(now ? std::move(now) : TimeSource([] { return Clock::now(); })) {}

BreakerState CircuitBreaker::StateLocked(Clock::time_point now) const {
  if (!open_) return BreakerState::kClosed;
  return now >= open_until_ ? BreakerState::kHalfOpen : BreakerState::kOpen;
}

std::optional<BreakerState> CircuitBreaker::TakeChangeLocked(BreakerState now_state) {
  if (now_state == reported_) return std::nullopt;
  reported_ = now_state;
  return now_state;
}

void CircuitBreaker::Notify(std::optional<BreakerState> change) const {
  if (change && listener_) listener_(*change);
}

CircuitBreaker::Permit CircuitBreaker::Acquire() {
  Permit p;
  if (failures_ <= 0) {
    p.allowed = true;
    return p;
  }
  std::optional<BreakerState> change;
  {
    std::lock_guard lock(mu_);
    const auto now = now_();
    const BreakerState before = StateLocked(now);
    p.state = before;
    p.open_until = open_until_;
    if (before == BreakerState::kClosed) {
      p.allowed = true;
    } else if (before == BreakerState::kHalfOpen && !probe_in_flight_) {
      probe_in_flight_ = true;
      p.allowed = true;
      p.probe = true;
    }
    change = TakeChangeLocked(before);
  }
  Notify(change);
  return p;
}

bool CircuitBreaker::WouldAllow() const {
  if (failures_ <= 0) return true;
  std::lock_guard lock(mu_);
  const BreakerState s = StateLocked(now_());
  return s == BreakerState::kClosed || (s == BreakerState::kHalfOpen && !probe_in_flight_);
}

void CircuitBreaker::Success() {
  if (failures_ <= 0) return;
  std::optional<BreakerState> change;
  {
    std::lock_guard lock(mu_);
    consecutive_ = 0;
    open_ = false;
    probe_in_flight_ = false;
    change = TakeChangeLocked(BreakerState::kClosed);
  }
  Notify(change);
}

void CircuitBreaker::Failure() {
  if (failures_ <= 0) return;
  std::optional<BreakerState> change;
  {
    std::lock_guard lock(mu_);
    const auto now = now_();
    ++consecutive_;
    // A failed probe (or any failure while open) re-opens at once; a closed
    // breaker opens at the threshold.
    if (open_ || consecutive_ >= failures_) {
      open_ = true;
      open_until_ = now + open_for_;
    }
    probe_in_flight_ = false;
    change = TakeChangeLocked(StateLocked(now));
  }
  Notify(change);
}

void CircuitBreaker::Abandon(const Permit& permit) {
  if (!permit.probe) return;
  std::lock_guard lock(mu_);
  probe_in_flight_ = false;
}

BreakerState CircuitBreaker::state() const {
  if (failures_ <= 0) return BreakerState::kClosed;
  std::lock_guard lock(mu_);
  return StateLocked(now_());
}

CircuitBreaker::Clock::time_point CircuitBreaker::open_until() const {
  std::lock_guard lock(mu_);
  return open_until_;
}

int CircuitBreaker::consecutive_failures() const {
  std::lock_guard lock(mu_);
  return consecutive_;
}

void CircuitBreaker::SetListener(Listener listener) {
  std::lock_guard lock(mu_);
  listener_ = std::move(listener);
}

}  // namespace locomem::agent
