// SIGINT/SIGTERM handling without a signal handler or any global flag.
//
// The constructor blocks SIGINT and SIGTERM in the calling thread (every
// thread created afterwards inherits the mask, so construct it first, before
// any other thread exists) and starts a watcher thread that receives them with
// sigtimedwait. The owner either waits for the first signal (services:
// Wait()/WaitFor(), then drain) or polls requested() between units of work
// (long replays). An optional callback runs on the watcher thread for every
// signal, with how many have arrived so far, so a client can say what it is
// doing or give up on the second Ctrl-C.
//
// The destructor stops the watcher (it re-checks a flag every 100 ms, so the
// join is bounded without signalling it) and restores the constructing
// thread's previous signal mask.
// Thread safety: all methods may be called from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <functional>
#include <mutex>
#include <thread>

namespace locomem {

class SignalWatcher {
 public:
  /// Runs on the watcher thread for each SIGINT/SIGTERM; `count` is 1 for
  /// the first signal, 2 for the second...
  using OnSignal = std::function<void(int signo, int count)>;

  explicit SignalWatcher(OnSignal on_signal = {});
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  /// Blocks until a signal arrives or Trigger() is called; returns the first
  /// signal's number (0 for Trigger()).
  int Wait();
  /// As Wait(), but gives up after `timeout`; returns -1 when nothing happened.
  int WaitFor(std::chrono::milliseconds timeout);
  /// Requests a stop programmatically (tests, fatal errors).
  void Trigger();
  /// True once a signal arrived or Trigger() was called; a stable flag that
  /// loops may poll through a pointer.
  [[nodiscard]] const std::atomic<bool>& requested() const { return requested_; }
  /// The first signal's number, 0 for Trigger(), -1 before either.
  [[nodiscard]] int signal_number() const;

 private:
  void Watch();
  void Record(int signo);

  OnSignal on_signal_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::atomic<bool> requested_{false};
  std::atomic<bool> done_{false};
  int signal_ = -1;
  int count_ = 0;
  sigset_t previous_{};
  std::thread watcher_;
};

}  // namespace locomem
