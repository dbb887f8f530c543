#include "locomem/signal_watcher.h"

#include <pthread.h>

#include <ctime>

namespace locomem {
namespace {

sigset_t WatchedSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

SignalWatcher::SignalWatcher(OnSignal on_signal) : on_signal_(std::move(on_signal)) {
  const sigset_t set = WatchedSignals();
  pthread_sigmask(SIG_BLOCK, &set, &previous_);
  watcher_ = std::thread([this] { Watch(); });
}

SignalWatcher::~SignalWatcher() {
  done_ = true;
  if (watcher_.joinable()) watcher_.join();
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

void SignalWatcher::Watch() {
  const sigset_t set = WatchedSignals();
  // The tick lets the destructor stop the watcher without signalling it.
  const timespec tick{0, 100L * 1000L * 1000L};
  while (!done_) {
    const int signo = sigtimedwait(&set, nullptr, &tick);
    if (signo > 0) Record(signo);
  }
}

void SignalWatcher::Record(int signo) {
  int count = 0;
  {
    std::lock_guard lock(mu_);
    if (signal_ < 0) signal_ = signo;
    count = ++count_;
    requested_ = true;
  }
  cv_.notify_all();
  if (on_signal_ && signo > 0) on_signal_(signo, count);
}

void SignalWatcher::Trigger() {
  Record(0);
}

int SignalWatcher::signal_number() const {
  std::lock_guard lock(mu_);
  return signal_;
}

int SignalWatcher::Wait() {
  std::unique_lock lock(mu_);
  cv_.wait(lock, [this] { return requested_.load(); });
  return signal_;
}

int SignalWatcher::WaitFor(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  if (!cv_.wait_for(lock, timeout, [this] { return requested_.load(); })) return -1;
  return signal_;
}

}  // namespace locomem
