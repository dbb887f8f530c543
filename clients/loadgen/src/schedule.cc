#include "locomem/loadgen/schedule.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace locomem::loadgen {
namespace {
constexpr double kMaxEvents = 1e8;

// Smallest k with k / rate >= t (events due at or after t), robust to
// rounding: k * (1/rate) must not fall just below t because of binary error.
std::int64_t FirstAtOrAfter(double t, double rate) {
  auto k = static_cast<std::int64_t>(std::ceil(t * rate - 1e-9));
  return std::max<std::int64_t>(k, 0);
}
}  // namespace

Status ValidateSchedule(const ScheduleConfig& cfg) {
  if (cfg.sessions < 1) return InvalidArgument("sessions must be >= 1, got " + std::to_string(cfg.sessions));
  if (!std::isfinite(cfg.rate_per_session) || cfg.rate_per_session <= 0) {
    return InvalidArgument("rate must be a finite number of events per second > 0");
  }
  if (!std::isfinite(cfg.duration_s) || cfg.duration_s <= 0) {
    return InvalidArgument("duration must be a finite number of seconds > 0");
  }
  if (!std::isfinite(cfg.warmup_s) || cfg.warmup_s < 0) {
    return InvalidArgument("warmup must be a finite number of seconds >= 0");
  }
  if (cfg.count && *cfg.count < 1) return InvalidArgument("count must be >= 1");
  const double events = (cfg.warmup_s + cfg.duration_s) * cfg.rate_per_session * cfg.sessions;
  if (events > kMaxEvents && !(cfg.count && static_cast<double>(*cfg.count) <= kMaxEvents)) {
    return InvalidArgument("the run would send " + std::to_string(static_cast<std::int64_t>(events)) +
                           " events; the limit is 100000000 (shorten --duration or set --count)");
  }
  return Status::Ok();
}

Schedule::Schedule(const ScheduleConfig& cfg) : cfg_(cfg) {
  total_rate_ = cfg.rate_per_session * cfg.sessions;
  // Events due strictly before warmup + duration.
  size_ = FirstAtOrAfter(cfg.warmup_s + cfg.duration_s, total_rate_);
  if (cfg.count) size_ = std::min(size_, *cfg.count);
  first_measured_ = std::min(FirstAtOrAfter(cfg.warmup_s, total_rate_), size_);
}

std::optional<Slot> Schedule::At(std::int64_t k) const {
  if (k < 0 || k >= size_) return std::nullopt;
  Slot s;
  s.index = k;
  s.session = static_cast<int>(k % cfg_.sessions);
  s.sequence = k / cfg_.sessions;
  s.offset_s = static_cast<double>(k) / total_rate_;
  s.measured = k >= first_measured_;
  return s;
}

}  // namespace locomem::loadgen
