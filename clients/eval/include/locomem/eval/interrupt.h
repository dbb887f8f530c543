// Ctrl-C handling for long replays, without a signal handler or any global
// flag: the constructor blocks SIGINT and SIGTERM in the calling thread (so
// every thread created afterwards inherits the mask) and a watcher thread
// receives them with sigwait(). The first signal sets stop(); a second one
// ends the process at once with status 130 (the user insists).
//
// Construct it before any other thread exists (first thing in main or the
// command), keep it alive for the run. The destructor stops the watcher
// (woken by a thread-directed SIGUSR2; it also re-checks a flag every 200 ms,
// so the join can never block forever) and restores the previous signal mask
// of the constructing thread.
// Thread safety: stop() may be read from any thread.
#pragma once

#include <atomic>
#include <csignal>
#include <thread>

namespace locomem::eval {

class InterruptWatcher {
 public:
  InterruptWatcher();
  ~InterruptWatcher();
  InterruptWatcher(const InterruptWatcher&) = delete;
  InterruptWatcher& operator=(const InterruptWatcher&) = delete;

  [[nodiscard]] const std::atomic<bool>& stop() const { return stop_; }
  [[nodiscard]] int signal_number() const { return signal_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<bool> done_{false};  ///< set by the destructor
  std::atomic<int> signal_{0};
  sigset_t previous_{};
  std::thread watcher_;
};

}  // namespace locomem::eval
