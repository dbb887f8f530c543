#include "locomem/eval/interrupt.h"

#include <pthread.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace locomem::eval {
namespace {

// SIGUSR2 only wakes the watcher when the run is over (sent to that thread).
sigset_t WatchedSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);
  return set;
}

// The watcher re-checks `done_` at least this often, so it ends even if the
// wake-up signal were lost (e.g. consumed by another sigwait in the process).
constexpr long kPollNanos = 200L * 1000L * 1000L;

}  // namespace

InterruptWatcher::InterruptWatcher() {
  const sigset_t set = WatchedSignals();
  pthread_sigmask(SIG_BLOCK, &set, &previous_);
  watcher_ = std::thread([this] {
    const sigset_t watched = WatchedSignals();
    const timespec poll{0, kPollNanos};
    while (!done_.load()) {
      const int sig = sigtimedwait(&watched, nullptr, &poll);
      if (sig < 0) continue;         // EAGAIN (poll tick) or EINTR
      if (sig == SIGUSR2) continue;  // wake-up: the loop condition decides
      if (stop_.exchange(true)) {
        std::fputs("\nlocomem: interrupted twice, exiting now\n", stderr);
        std::_Exit(130);
      }
      signal_ = sig;
      std::fputs("\nlocomem: stopping after the current event (Ctrl-C again to quit at once)\n", stderr);
    }
  });
}

InterruptWatcher::~InterruptWatcher() {
  done_.store(true);
  // Prompt wake-up; the poll tick bounds the wait if it does not arrive.
  pthread_kill(watcher_.native_handle(), SIGUSR2);
  watcher_.join();
  // A wake-up that arrived after the watcher left must not stay pending for
  // this thread once the mask is restored (SIGUSR2's default action kills).
  const sigset_t usr2 = [] {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGUSR2);
    return s;
  }();
  const timespec zero{0, 0};
  while (sigtimedwait(&usr2, nullptr, &zero) == SIGUSR2) {
  }
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

}  // namespace locomem::eval
