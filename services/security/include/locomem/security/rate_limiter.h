// Token-bucket rate limiting keyed by session id or client identity.
//
// Each key owns a bucket of `burst` tokens refilled at `rate_per_second`; a
// request takes one token or is refused with the time until one is available.
// Memory is bounded: buckets are spread over shards (one mutex each, so
// unrelated keys rarely contend) and a shard holding more than
// max_keys/shards buckets first drops buckets idle long enough to be full
// again (dropping those changes no decision), then the least recently used.
//
// Thread safety: Acquire() may be called concurrently from any thread.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace locomem::security {

struct RateLimitConfig {
  double rate_per_second = 0;  // <= 0 disables the limit
  double burst = 1;            // bucket size (>= 1)
  size_t max_keys = 100000;    // bound on tracked keys
  size_t shards = 16;
  [[nodiscard]] bool enabled() const { return rate_per_second > 0; }
};

struct RateDecision {
  bool allowed = true;
  double retry_after_seconds = 0;  // > 0 when refused
};

class RateLimiter {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;

  /// `clock` defaults to steady_clock::now; tests inject a manual clock.
  explicit RateLimiter(RateLimitConfig config, Clock clock = {});

  /// Takes one token from `key`'s bucket. Always allowed when disabled.
  RateDecision Acquire(std::string_view key);

  /// Number of buckets currently tracked (for tests and metrics).
  [[nodiscard]] size_t size() const;
  [[nodiscard]] const RateLimitConfig& config() const { return config_; }

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point last;
  };
  struct Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, Bucket> buckets;
  };
  void Evict(Shard& shard, std::chrono::steady_clock::time_point now) const;

  RateLimitConfig config_;
  Clock clock_;
  size_t per_shard_cap_;
  std::vector<std::unique_ptr<Shard>> shards_;
};

}  // namespace locomem::security
