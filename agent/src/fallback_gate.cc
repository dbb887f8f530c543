#include "fallback_gate.h"

#include <spdlog/spdlog.h>

#include <cstdio>

namespace locomem::agent {
namespace {

using Clock = std::chrono::steady_clock;

std::string Seconds(Clock::duration d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f s", std::chrono::duration<double>(d).count());
  return buf;
}

std::string Millis(Clock::duration d) {
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms";
}

}  // namespace

FallbackGate OpenFallbackGate(CircuitBreaker& breaker, const std::string& primary,
                              std::optional<Clock::time_point> deadline, std::chrono::milliseconds reserve) {
  FallbackGate g;
  if (deadline) {
    const auto now = Clock::now();
    g.primary_deadline = *deadline - reserve;
    if (now >= *g.primary_deadline) {
      g.skip = true;
      g.label = "deadline";
      g.text = primary + " skipped: " + Millis(*deadline - now) +
               " left before the deadline, not more than the " + Millis(reserve) + " kept for the fallback";
      return g;
    }
  }
  g.permit = breaker.Acquire();
  if (g.permit.allowed) return g;
  g.skip = true;
  if (g.permit.state == BreakerState::kOpen) {
    g.label = "circuit_open";
    g.text = primary + " skipped: circuit open for another " + Seconds(g.permit.open_until - Clock::now()) +
             " after " + std::to_string(breaker.consecutive_failures()) + " consecutive failure(s)";
  } else {
    g.label = "circuit_half_open";
    g.text = primary + " skipped: circuit half-open, a probe call to it is in flight";
  }
  return g;
}

void WatchBreaker(CircuitBreaker& breaker, const std::string& primary, FallbackObserver* observer) {
  breaker.SetListener([primary, observer](BreakerState s) {
    spdlog::warn("{} circuit breaker: {}", primary, BreakerStateName(s));
    if (observer) observer->OnBreakerState(primary, s);
  });
}

}  // namespace locomem::agent
