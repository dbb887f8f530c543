// Graceful-shutdown signal handling without global state.
//
// ShutdownSignal blocks SIGTERM and SIGINT in the constructing thread (and so
// in every thread created after it: construct it first in main()) and owns a
// watcher thread that waits for them with sigtimedwait. No signal handler and
// no global flag is involved; the owner (the binary's App object) waits on
// Wait()/WaitFor() and then drains its servers.
//
// Thread safety: all methods may be called from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace locomem::service {

class ShutdownSignal {
 public:
  ShutdownSignal();
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// Blocks until SIGTERM/SIGINT arrives or Trigger() is called; returns the
  /// signal number (0 for Trigger()).
  int Wait();
  /// As Wait(), but gives up after `timeout`; returns -1 when nothing happened.
  int WaitFor(std::chrono::milliseconds timeout);
  /// Requests shutdown programmatically (tests, fatal errors).
  void Trigger();
  bool Requested() const { return requested_.load(); }

 private:
  void Watch();
  void Set(int signo);

  std::mutex mu_;
  std::condition_variable cv_;
  std::atomic<bool> requested_{false};
  std::atomic<bool> stop_{false};
  int signal_ = -1;
  std::thread watcher_;
};

}  // namespace locomem::service
