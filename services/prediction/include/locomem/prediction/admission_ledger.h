// The events admitted and not yet started, by the time each must start at
// the latest (its call deadline, capped by server.decision_budget_ms after
// its admission). Readiness follows it: while the oldest waiting event is
// past that time, the instance cannot answer in time and reports
// NOT_SERVING (docs/RELIABILITY.md, Overload).
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <optional>
#include <set>

namespace locomem::prediction {

class AdmissionLedger {
 public:
  using Clock = std::chrono::steady_clock;
  using Entry = std::multiset<Clock::time_point>::iterator;

  /// Records an event that must start by `start_by`.
  Entry Admit(Clock::time_point start_by) {
    std::lock_guard lock(mu_);
    return waiting_.insert(start_by);
  }
  /// The event started (or was dropped); each entry exactly once.
  void Started(Entry entry) {
    std::lock_guard lock(mu_);
    waiting_.erase(entry);
  }
  /// The earliest start-by time of a waiting event.
  [[nodiscard]] std::optional<Clock::time_point> Earliest() const {
    std::lock_guard lock(mu_);
    if (waiting_.empty()) return std::nullopt;
    return *waiting_.begin();
  }
  /// True when a waiting event is past its start-by time at `now`.
  [[nodiscard]] bool Late(Clock::time_point now) const {
    const auto earliest = Earliest();
    return earliest && *earliest < now;
  }
  [[nodiscard]] std::size_t waiting() const {
    std::lock_guard lock(mu_);
    return waiting_.size();
  }

 private:
  mutable std::mutex mu_;
  std::multiset<Clock::time_point> waiting_;
};

}  // namespace locomem::prediction
