#include "locomem/prediction/arrival_lateness.h"

#include <algorithm>
#include <functional>

namespace locomem::prediction {

ArrivalLateness::ArrivalLateness(Options options)
    : options_(options),
      per_shard_cap_(std::max<std::size_t>(1, options.max_sessions / std::max(1, options.shard_count))) {
  for (int i = 0; i < std::max(1, options_.shard_count); ++i) shards_.push_back(std::make_unique<Shard>());
}

ArrivalLateness::Shard& ArrivalLateness::ShardOf(std::string_view session_id) const {
  return *shards_[std::hash<std::string_view>{}(session_id) % shards_.size()];
}

void ArrivalLateness::EvictLocked(Shard& shard, Clock::time_point now) const {
  // Oldest last: drop idle sessions, then the least recently seen over the cap.
  while (!shard.lru.empty()) {
    const auto it = shard.sessions.find(shard.lru.back());
    const bool idle = now - it->second.last_seen > options_.idle_timeout;
    if (!idle && shard.sessions.size() <= per_shard_cap_) break;
    shard.sessions.erase(it);
    shard.lru.pop_back();
  }
}

std::chrono::microseconds ArrivalLateness::Observe(std::string_view session_id, std::chrono::microseconds age,
                                                   Clock::time_point now) {
  Shard& shard = ShardOf(session_id);
  std::lock_guard lock(shard.mu);
  auto it = shard.sessions.find(std::string(session_id));
  if (it == shard.sessions.end()) {
    shard.lru.emplace_front(session_id);
    it = shard.sessions.emplace(shard.lru.front(), Session{}).first;
    it->second.lru = shard.lru.begin();
  } else {
    shard.lru.splice(shard.lru.begin(), shard.lru, it->second.lru);
  }
  Session& s = it->second;
  s.last_seen = now;
  s.ages_us[s.count % kWindow] = age.count();
  ++s.count;
  const std::size_t held = std::min(s.count, kWindow);
  const std::int64_t baseline = *std::min_element(s.ages_us.begin(), s.ages_us.begin() + held);
  EvictLocked(shard, now);
  return std::chrono::microseconds(age.count() - baseline);
}

void ArrivalLateness::Forget(std::string_view session_id) {
  Shard& shard = ShardOf(session_id);
  std::lock_guard lock(shard.mu);
  const auto it = shard.sessions.find(std::string(session_id));
  if (it == shard.sessions.end()) return;
  shard.lru.erase(it->second.lru);
  shard.sessions.erase(it);
}

std::size_t ArrivalLateness::size() const {
  std::size_t n = 0;
  for (const auto& shard : shards_) {
    std::lock_guard lock(shard->mu);
    n += shard->sessions.size();
  }
  return n;
}

}  // namespace locomem::prediction
