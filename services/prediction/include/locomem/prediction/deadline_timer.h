// Runs callbacks at given times on one thread of its own.
//
// Used to answer an admitted event at its latest start when it has not
// started by then: a shed answer that comes when the event's turn finally
// arrives comes too late to be of use, so it is given at the moment the
// event can no longer be answered in time.
//
// Callbacks run one at a time on the timer's thread, outside its lock, and
// must be short (they may schedule more). There is no cancellation: a
// callback checks whether it is still needed (e.g. through a weak_ptr).
// Callbacks still pending at destruction are dropped, not run.
//
// Thread safety: At may be called from any thread, callbacks included.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

namespace locomem::prediction {

class DeadlineTimer {
 public:
  using Clock = std::chrono::steady_clock;
  DeadlineTimer();
  ~DeadlineTimer();
  DeadlineTimer(const DeadlineTimer&) = delete;
  DeadlineTimer& operator=(const DeadlineTimer&) = delete;

  /// Runs `callback` at `when` (at once if it has passed).
  void At(Clock::time_point when, std::function<void()> callback);
  /// Callbacks not yet run.
  [[nodiscard]] std::size_t pending() const;

 private:
  void Loop();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  // By time, then arrival (FIFO among equal times); guarded by mu_.
  std::map<std::pair<Clock::time_point, std::uint64_t>, std::function<void()>> due_;
  std::uint64_t next_order_ = 0;  // guarded by mu_
  bool stop_ = false;             // guarded by mu_
  std::thread thread_;
};

}  // namespace locomem::prediction
