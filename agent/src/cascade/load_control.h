// Load control of the cascade's LLM path: a bounded job queue that sheds
// routine jobs before safety-critical ones, the token ledger (per event,
// per session, per UTC day, optional daily budget); the circuit breaker is
// the shared one of locomem/agent/circuit_breaker.h.
// Internal to agent/src/cascade. Thread safety: every class is internally
// locked; all methods may be called concurrently.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "locomem/agent/circuit_breaker.h"

namespace locomem::agent::cascade {

/// FIFO of jobs with at most `capacity` waiting. `Job` is copyable and has a
/// `bool safety_critical() const`. Pop takes the oldest safety-critical job
/// first (it is the one whose revision matters most), else the oldest.
template <typename Job>
class SheddingQueue {
 public:
  explicit SheddingQueue(std::size_t capacity) : capacity_(capacity) {}

  struct Admission {
    bool admitted = false;
    std::optional<Job> evicted;  ///< a routine job shed to make room
  };

  /// Full queue: a safety-critical job evicts the newest routine one (which
  /// is returned to be resolved by the caller); a routine job, or a
  /// safety-critical one facing only safety-critical jobs, is refused.
  Admission Push(Job job) {
    Admission a;
    {
      std::lock_guard lock(mu_);
      if (closed_) return a;
      if (jobs_.size() >= capacity_) {
        if (!job.safety_critical()) return a;
        auto victim = jobs_.end();
        for (auto it = jobs_.end(); it != jobs_.begin();) {
          --it;
          if (!it->safety_critical()) {
            victim = it;
            break;
          }
        }
        if (victim == jobs_.end()) return a;
        a.evicted = *victim;
        jobs_.erase(victim);
      }
      jobs_.push_back(std::move(job));
      a.admitted = true;
    }
    cv_.notify_one();
    return a;
  }

  /// Blocks until a job is available (returned) or the queue is closed
  /// (nullopt).
  std::optional<Job> Pop() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return closed_ || !jobs_.empty(); });
    if (jobs_.empty()) return std::nullopt;
    auto pick = jobs_.begin();
    for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
      if (it->safety_critical()) {
        pick = it;
        break;
      }
    }
    Job j = std::move(*pick);
    jobs_.erase(pick);
    return j;
  }

  /// Refuses further jobs, wakes the workers, returns the jobs still waiting.
  std::vector<Job> Close() {
    std::vector<Job> rest;
    {
      std::lock_guard lock(mu_);
      closed_ = true;
      rest.assign(jobs_.begin(), jobs_.end());
      jobs_.clear();
    }
    cv_.notify_all();
    return rest;
  }

  [[nodiscard]] std::size_t size() const {
    std::lock_guard lock(mu_);
    return jobs_.size();
  }

 private:
  const std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool closed_ = false;
};

/// Token accounting: totals per session and per UTC day; the daily budget.
class TokenLedger {
 public:
  explicit TokenLedger(std::int64_t daily_budget) : budget_(daily_budget) {}
  /// True when a budget is set and today's tokens reached it.
  [[nodiscard]] bool Exhausted() const;
  void Add(const std::string& session_id, std::int64_t tokens);
  [[nodiscard]] std::int64_t Session(const std::string& session_id) const;
  void ForgetSession(const std::string& session_id);
  [[nodiscard]] std::int64_t Today() const;
  [[nodiscard]] std::int64_t Total() const;

 private:
  static std::int64_t UtcDay();
  void Roll() const;  // resets the day's total when the UTC day changed; mu_ held

  const std::int64_t budget_;
  mutable std::mutex mu_;
  mutable std::int64_t day_ = UtcDay();
  mutable std::int64_t today_ = 0;
  std::int64_t total_ = 0;
  std::unordered_map<std::string, std::int64_t> sessions_;
};

// The circuit breaker is the shared locomem::agent::CircuitBreaker
// (locomem/agent/circuit_breaker.h): closed / open / half-open with one probe.
using ::locomem::agent::CircuitBreaker;

}  // namespace locomem::agent::cascade
