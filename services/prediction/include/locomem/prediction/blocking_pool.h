// A fixed set of threads for the short blocking work of unary calls
// served on gRPC's callback API (a session read, an end of session, a
// feedback), which must not run on gRPC's own threads.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace locomem::prediction::internal {

class BlockingPool {
 public:
  /// Starts `threads` (at least 1) threads.
  explicit BlockingPool(int threads);
  /// Runs what is queued, then joins the threads.
  ~BlockingPool();
  BlockingPool(const BlockingPool&) = delete;
  BlockingPool& operator=(const BlockingPool&) = delete;

  /// Queues `work`. The queue is not bounded here: each item is a call that
  /// passed its caller's token check and holds one of its call slots.
  void Submit(std::function<void()> work);

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;  // guarded by mu_
  bool stop_ = false;                        // guarded by mu_
  std::vector<std::thread> threads_;
};

}  // namespace locomem::prediction::internal
