// How late an event arrives, measured against its own session's clock.
//
// The decision budget is what the wearer can wait between the capture of an
// event and its answer. Time an event spent before the server saw it (a
// gateway's queue, a congested link, a client that waits for the previous
// answer of the session) is part of that wait, so admission counts it. But
// the capture time comes from the glasses' clock, which may be off by more
// than the whole budget. So lateness is not `now - capture`: it is that age
// minus the smallest age among the session's recent events (the session's
// baseline: its clock offset plus its fastest path here). A constant skew
// cancels out; an event that arrives slower than its session's recent best
// is late by the difference.
//
// The baseline is the minimum over the last `window` events, so a clock that
// is stepped (NTP, a reboot) is forgiven after that many events; until then
// a stepped-back clock makes events look late (they are shed or fast-pathed,
// never answered wrongly), and a stepped-forward one makes them look early.
// Sessions idle for `idle_timeout` are forgotten; at most `max_sessions` are
// kept (the least recently seen go first).
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace locomem::prediction {

class ArrivalLateness {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kWindow = 16;  ///< events that set a session's baseline
  struct Options {
    std::size_t max_sessions = 65536;
    std::chrono::seconds idle_timeout{600};
    int shard_count = 16;
  };

  ArrivalLateness() : ArrivalLateness(Options{}) {}
  explicit ArrivalLateness(Options options);

  /// Records an event of `session_id` that arrives `age` after its capture
  /// (server wall clock minus capture time; negative when the glasses' clock
  /// is ahead) and returns how much later than its session's baseline it
  /// arrived (>= 0; 0 for a session's first event).
  std::chrono::microseconds Observe(std::string_view session_id, std::chrono::microseconds age,
                                    Clock::time_point now = Clock::now());
  /// Forgets a session (its STM was cleared: the next event starts a baseline).
  void Forget(std::string_view session_id);
  /// Sessions with a baseline (for tests and metrics).
  [[nodiscard]] std::size_t size() const;

 private:
  struct Session {
    std::array<std::int64_t, kWindow> ages_us{};
    std::size_t count = 0;  ///< events observed (the ring holds min(count, kWindow))
    Clock::time_point last_seen;
    std::list<std::string>::iterator lru;
  };
  struct Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, Session> sessions;  // guarded by mu
    std::list<std::string> lru;                         // most recent first; guarded by mu
  };
  Shard& ShardOf(std::string_view session_id) const;
  void EvictLocked(Shard& shard, Clock::time_point now) const;

  const Options options_;
  const std::size_t per_shard_cap_;
  std::vector<std::unique_ptr<Shard>> shards_;
};

}  // namespace locomem::prediction
