#include "locomem/service/shutdown.h"

#include <pthread.h>
#include <signal.h>

#include <cerrno>
#include <ctime>

namespace locomem::service {
namespace {

sigset_t ShutdownSet() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  const sigset_t set = ShutdownSet();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  watcher_ = std::thread([this] { Watch(); });
}

ShutdownSignal::~ShutdownSignal() {
  stop_ = true;
  if (watcher_.joinable()) watcher_.join();
}

void ShutdownSignal::Watch() {
  const sigset_t set = ShutdownSet();
  // A short timeout lets the destructor stop the watcher without sending a
  // signal to it.
  const timespec tick{0, 100 * 1000 * 1000};
  while (!stop_) {
    const int signo = sigtimedwait(&set, nullptr, &tick);
    if (signo > 0) Set(signo);
  }
}

void ShutdownSignal::Set(int signo) {
  {
    std::lock_guard lock(mu_);
    if (signal_ < 0) signal_ = signo;
    requested_ = true;
  }
  cv_.notify_all();
}

void ShutdownSignal::Trigger() {
  Set(0);
}

int ShutdownSignal::Wait() {
  std::unique_lock lock(mu_);
  cv_.wait(lock, [this] { return requested_.load(); });
  return signal_;
}

int ShutdownSignal::WaitFor(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  if (!cv_.wait_for(lock, timeout, [this] { return requested_.load(); })) return -1;
  return signal_;
}

}  // namespace locomem::service
