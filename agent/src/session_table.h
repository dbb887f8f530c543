// The pipeline's per-session counters (cycles and the last final mode),
// kept apart from Pipeline so that its locking and idle eviction read on
// their own. Internal to locomem_agent.
// Thread safety: every method may be called from any thread.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "locomem/agent/safety_guard.h"

namespace locomem::agent::detail {

struct SessionState {
  std::int64_t cycles = 0;
  /// The last final mode with its confidence and capture time: the guard's
  /// previous mode when STM is not used (NoMem, degraded).
  std::optional<PreviousMode> last;
  std::chrono::steady_clock::time_point last_touched{};
};

/// Per-session counters, sharded so that sessions never contend on one lock.
/// An entry idle for longer than `idle` (PipelineConfig::session_idle_eviction,
/// the STM's idle eviction) is gone: a returning session id starts afresh,
/// as its STM does. Each access sweeps its own shard; EvictIdle() sweeps all.
class SessionTable {
 public:
  explicit SessionTable(std::chrono::steady_clock::duration idle) : idle_(idle) {}
  SessionState Get(const std::string& id) {
    Shard& s = ShardFor(id);
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(s.mu);
    SweepLocked(s, now);
    const auto it = s.map.find(id);
    return it == s.map.end() ? SessionState{} : it->second;
  }
  void Complete(const std::string& id, const PreviousMode& final_mode) {
    Shard& s = ShardFor(id);
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(s.mu);
    SweepLocked(s, now);
    SessionState& st = s.map[id];
    ++st.cycles;
    st.last = final_mode;
    st.last_touched = now;
  }
  void Erase(const std::string& id) {
    Shard& s = ShardFor(id);
    std::lock_guard lock(s.mu);
    s.map.erase(id);
  }
  std::size_t EvictIdle() {
    const auto now = std::chrono::steady_clock::now();
    std::size_t evicted = 0;
    for (Shard& s : shards_) {
      std::lock_guard lock(s.mu);
      const std::size_t before = s.map.size();
      SweepLocked(s, now);
      evicted += before - s.map.size();
    }
    return evicted;
  }
  std::size_t Size() {
    std::size_t n = 0;
    for (Shard& s : shards_) {
      std::lock_guard lock(s.mu);
      n += s.map.size();
    }
    return n;
  }

 private:
  static constexpr std::size_t kShards = 32;
  struct Shard {
    std::mutex mu;
    std::unordered_map<std::string, SessionState> map;
  };
  void SweepLocked(Shard& s, std::chrono::steady_clock::time_point now) const {
    if (idle_ <= std::chrono::steady_clock::duration::zero()) return;
    std::erase_if(s.map, [&](const auto& kv) { return now - kv.second.last_touched > idle_; });
  }
  Shard& ShardFor(const std::string& id) { return shards_[std::hash<std::string>{}(id) % kShards]; }
  std::chrono::steady_clock::duration idle_;
  std::array<Shard, kShards> shards_;
};

}  // namespace locomem::agent::detail
