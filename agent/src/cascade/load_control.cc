// Token ledger and circuit breaker of the cascade (see load_control.h).
#include "cascade/load_control.h"

namespace locomem::agent::cascade {

std::int64_t TokenLedger::UtcDay() {
  const auto now = std::chrono::system_clock::now();
  return std::chrono::floor<std::chrono::days>(now).time_since_epoch().count();
}

void TokenLedger::Roll() const {
  const std::int64_t d = UtcDay();
  if (d != day_) {
    day_ = d;
    today_ = 0;
  }
}

bool TokenLedger::Exhausted() const {
  if (budget_ <= 0) return false;
  std::lock_guard lock(mu_);
  Roll();
  return today_ >= budget_;
}

void TokenLedger::Add(const std::string& session_id, std::int64_t tokens) {
  if (tokens <= 0) return;
  std::lock_guard lock(mu_);
  Roll();
  today_ += tokens;
  total_ += tokens;
  sessions_[session_id] += tokens;
}

std::int64_t TokenLedger::Session(const std::string& session_id) const {
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(session_id);
  return it == sessions_.end() ? 0 : it->second;
}

void TokenLedger::ForgetSession(const std::string& session_id) {
  std::lock_guard lock(mu_);
  sessions_.erase(session_id);
}

std::int64_t TokenLedger::Today() const {
  std::lock_guard lock(mu_);
  Roll();
  return today_;
}

std::int64_t TokenLedger::Total() const {
  std::lock_guard lock(mu_);
  return total_;
}

bool CircuitBreaker::Allow() const {
  if (failures_ <= 0) return true;
  std::lock_guard lock(mu_);
  return std::chrono::steady_clock::now() >= open_until_;
}

void CircuitBreaker::Success() {
  std::lock_guard lock(mu_);
  consecutive_ = 0;
}

void CircuitBreaker::Failure() {
  if (failures_ <= 0) return;
  std::lock_guard lock(mu_);
  if (++consecutive_ >= failures_) open_until_ = std::chrono::steady_clock::now() + open_for_;
}

}  // namespace locomem::agent::cascade
