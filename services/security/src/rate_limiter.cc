#include "locomem/security/rate_limiter.h"

#include <algorithm>

namespace locomem::security {

RateLimiter::RateLimiter(RateLimitConfig config, Clock clock) : config_(config), clock_(std::move(clock)) {
  if (!clock_) clock_ = [] { return std::chrono::steady_clock::now(); };
  config_.burst = std::max(1.0, config_.burst);
  config_.shards = std::max<size_t>(1, config_.shards);
  config_.max_keys = std::max(config_.max_keys, config_.shards);
  per_shard_cap_ = config_.max_keys / config_.shards;
  shards_.reserve(config_.shards);
  for (size_t i = 0; i < config_.shards; ++i) shards_.push_back(std::make_unique<Shard>());
}

RateDecision RateLimiter::Acquire(std::string_view key) {
  if (!config_.enabled()) return {};
  const auto now = clock_();
  Shard& shard = *shards_[std::hash<std::string_view>{}(key) % shards_.size()];
  std::lock_guard lock(shard.mu);
  auto it = shard.buckets.find(std::string(key));
  if (it == shard.buckets.end()) {
    if (shard.buckets.size() >= per_shard_cap_) Evict(shard, now);
    it = shard.buckets.emplace(std::string(key), Bucket{config_.burst, now}).first;
  } else {
    const double elapsed = std::chrono::duration<double>(now - it->second.last).count();
    it->second.tokens =
        std::min(config_.burst, it->second.tokens + std::max(0.0, elapsed) * config_.rate_per_second);
    it->second.last = now;
  }
  Bucket& b = it->second;
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return {};
  }
  return {false, (1.0 - b.tokens) / config_.rate_per_second};
}

void RateLimiter::Evict(Shard& shard, std::chrono::steady_clock::time_point now) const {
  // A bucket idle for burst/rate seconds is full again: forgetting it is lossless.
  const auto refill = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(config_.burst / config_.rate_per_second));
  std::erase_if(shard.buckets, [&](const auto& kv) { return now - kv.second.last >= refill; });
  if (shard.buckets.size() < per_shard_cap_) return;
  // Still full of active keys: drop the least recently used one (bounded memory
  // matters more than perfect fairness for a flood of distinct keys).
  auto oldest = std::min_element(shard.buckets.begin(), shard.buckets.end(),
                                 [](const auto& a, const auto& b) { return a.second.last < b.second.last; });
  shard.buckets.erase(oldest);
}

size_t RateLimiter::size() const {
  size_t n = 0;
  for (const auto& s : shards_) {
    std::lock_guard lock(s->mu);
    n += s->buckets.size();
  }
  return n;
}

}  // namespace locomem::security
