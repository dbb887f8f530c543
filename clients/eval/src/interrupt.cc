#include "locomem/eval/interrupt.h"

#include <pthread.h>

#include <cstdio>
#include <cstdlib>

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

}  // namespace

InterruptWatcher::InterruptWatcher() {
  const sigset_t set = WatchedSignals();
  pthread_sigmask(SIG_BLOCK, &set, &previous_);
  watcher_ = std::thread([this] {
    const sigset_t watched = WatchedSignals();
    while (true) {
      int sig = 0;
      if (sigwait(&watched, &sig) != 0) continue;
      if (sig == SIGUSR2) return;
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
  pthread_kill(watcher_.native_handle(), SIGUSR2);
  watcher_.join();
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

}  // namespace locomem::eval
