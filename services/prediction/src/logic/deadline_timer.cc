#include "locomem/prediction/deadline_timer.h"

namespace locomem::prediction {

DeadlineTimer::DeadlineTimer() : thread_([this] { Loop(); }) {}

DeadlineTimer::~DeadlineTimer() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void DeadlineTimer::At(Clock::time_point when, std::function<void()> callback) {
  bool earliest = false;
  {
    std::lock_guard lock(mu_);
    earliest = due_.empty() || when < due_.begin()->first.first;
    due_.emplace(std::make_pair(when, next_order_++), std::move(callback));
  }
  if (earliest) cv_.notify_all();
}

std::size_t DeadlineTimer::pending() const {
  std::lock_guard lock(mu_);
  return due_.size();
}

void DeadlineTimer::Loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (due_.empty()) {
      cv_.wait(lock, [&] { return stop_ || !due_.empty(); });
      continue;
    }
    const auto next = due_.begin();
    if (Clock::now() < next->first.first) {
      cv_.wait_until(lock, next->first.first);
      continue;
    }
    std::function<void()> callback = std::move(next->second);
    due_.erase(next);
    lock.unlock();
    callback();
    lock.lock();
  }
}

}  // namespace locomem::prediction
