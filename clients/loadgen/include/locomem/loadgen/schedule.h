// The open-loop arrival schedule of a load run.
//
// Events are due at fixed times decided before the run, independent of how
// fast the server answers, so a slow server cannot slow the load down
// (no coordinated omission): event k of the whole run is due at
// k / total_rate seconds after the start and belongs to session k mod N, as
// its (k div N)-th event. Every session thus sends at exactly `rate` events
// per second, and the sessions are staggered evenly (1 / total_rate apart)
// instead of all firing at once.
//
// Events due before `warmup` seconds are sent but not measured. The run ends
// at warmup + duration seconds, or after `count` events, whichever is first.
//
// Thread safety: immutable after construction; all methods are const.
#pragma once

#include <cstdint>
#include <optional>

#include "locomem/status.h"

namespace locomem::loadgen {

struct ScheduleConfig {
  int sessions = 1;
  double rate_per_session = 1.0;  ///< events per second per session
  double duration_s = 10.0;       ///< measured part of the run (after warm-up)
  double warmup_s = 0.0;
  std::optional<std::int64_t> count;  ///< cap on the total number of events
};

/// INVALID_ARGUMENT naming the field: sessions >= 1, rate > 0, duration > 0,
/// warmup >= 0, count >= 1, all finite, and at most 100 million events.
Status ValidateSchedule(const ScheduleConfig& cfg);

/// One scheduled event.
struct Slot {
  std::int64_t index = 0;     ///< k, position in the whole run
  int session = 0;            ///< k mod sessions
  std::int64_t sequence = 0;  ///< k div sessions: the session's own event number
  double offset_s = 0.0;      ///< due time, seconds after the start
  bool measured = false;      ///< offset_s >= warmup
};

class Schedule {
 public:
  /// `cfg` must pass ValidateSchedule.
  explicit Schedule(const ScheduleConfig& cfg);

  [[nodiscard]] double total_rate() const { return total_rate_; }
  /// Number of events in the run.
  [[nodiscard]] std::int64_t size() const { return size_; }
  /// Number of events that are measured (due at or after the warm-up).
  [[nodiscard]] std::int64_t measured_size() const { return size_ - first_measured_; }
  /// Event k; nullopt when k is outside [0, size()).
  [[nodiscard]] std::optional<Slot> At(std::int64_t k) const;
  [[nodiscard]] const ScheduleConfig& config() const { return cfg_; }

 private:
  ScheduleConfig cfg_;
  double total_rate_ = 0.0;
  std::int64_t size_ = 0;
  std::int64_t first_measured_ = 0;
};

}  // namespace locomem::loadgen
