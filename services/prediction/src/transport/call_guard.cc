#include "locomem/prediction/call_guard.h"

#include <grpcpp/server_context.h>

namespace locomem::prediction {

void CallSlots::Slot::Release() {
  if (owner_ == nullptr) return;
  std::lock_guard lock(owner_->mu_);
  const auto it = owner_->held_.find(principal_);
  if (it != owner_->held_.end() && --it->second == 0) owner_->held_.erase(it);
  owner_ = nullptr;
}

Result<CallSlots::Slot> CallSlots::Take(const std::string& principal) {
  std::lock_guard lock(mu_);
  std::size_t& n = held_[principal];
  if (max_ > 0 && n >= max_) {
    return ResourceExhausted("'" + principal + "' already has " + std::to_string(n) +
                             " calls open on this server (server.grpc_max_calls_per_principal); retry later");
  }
  ++n;
  return Slot(this, principal);
}

std::size_t CallSlots::held(const std::string& principal) const {
  std::lock_guard lock(mu_);
  const auto it = held_.find(principal);
  return it == held_.end() ? 0 : it->second;
}

FirstMessageTimer::FirstMessageTimer(std::chrono::milliseconds timeout) : timeout_(timeout) {
  if (timeout_.count() > 0) thread_ = std::thread([this] { Loop(); });
}

FirstMessageTimer::~FirstMessageTimer() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::uint64_t FirstMessageTimer::Arm(grpc::ServerContextBase* ctx) {
  if (timeout_.count() <= 0) return 0;
  std::lock_guard lock(mu_);
  const std::uint64_t ticket = next_ticket_++;
  const bool was_empty = armed_.empty();
  armed_.emplace(ticket, Armed{ctx, Clock::now() + timeout_});
  if (was_empty) cv_.notify_all();
  return ticket;
}

bool FirstMessageTimer::Disarm(std::uint64_t ticket) {
  if (ticket == 0) return false;
  std::lock_guard lock(mu_);
  // Cancelled calls have been removed by the timer thread.
  return armed_.erase(ticket) == 0;
}

void FirstMessageTimer::Loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (armed_.empty()) {
      cv_.wait(lock, [&] { return stop_ || !armed_.empty(); });
      continue;
    }
    // One timeout for all: the oldest ticket is due first.
    const auto oldest = armed_.begin();
    if (Clock::now() < oldest->second.due) {
      cv_.wait_until(lock, oldest->second.due);
      continue;
    }
    // Under the lock: Disarm cannot return (and the handler finish) meanwhile.
    oldest->second.ctx->TryCancel();
    armed_.erase(oldest);
  }
}

}  // namespace locomem::prediction
