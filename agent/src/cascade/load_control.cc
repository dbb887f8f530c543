// Token ledger of the cascade (see load_control.h).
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

}  // namespace locomem::agent::cascade
