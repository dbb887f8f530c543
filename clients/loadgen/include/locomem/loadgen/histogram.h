// A small HDR-style latency histogram: log-linear buckets with a bounded
// relative error, constant memory, O(1) recording.
//
// Layout: values below 2^S (S = sub_bucket_bits) get one bucket each; every
// octave [2^e, 2^(e+1)) above is split into 2^S equal buckets of width
// 2^(e-S). A bucket therefore spans at most 1/2^S of its lower edge (0.78 %
// with the default S = 7), like HdrHistogram with ~2 significant digits.
// Values above the highest trackable value are clamped into the last bucket
// (and counted in `clamped()`); negative values are recorded as 0.
//
// Min, max, count and sum are tracked exactly; percentiles return the
// highest value equivalent to the bucket they fall in (HdrHistogram's
// convention), capped at the exact maximum, so a percentile never
// understates the latency.
//
// Thread safety: none; callers serialise access (or keep one per thread and
// Merge()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace locomem::loadgen {

class Histogram {
 public:
  /// `sub_bucket_bits` in [1, 16]; `highest_trackable` >= 2^sub_bucket_bits.
  /// Out-of-range arguments are clamped to the nearest valid value.
  explicit Histogram(int sub_bucket_bits = 7, std::int64_t highest_trackable = std::int64_t{1} << 40);

  void Record(std::int64_t value);
  /// Adds every count of `other`. Both must have the same layout (same
  /// constructor arguments); otherwise values are re-recorded by bucket.
  void Merge(const Histogram& other);
  void Reset();

  [[nodiscard]] std::int64_t count() const { return count_; }
  [[nodiscard]] std::int64_t min() const { return count_ == 0 ? 0 : min_; }
  [[nodiscard]] std::int64_t max() const { return count_ == 0 ? 0 : max_; }
  [[nodiscard]] double mean() const;
  [[nodiscard]] std::int64_t clamped() const { return clamped_; }

  /// Smallest recorded-equivalent value v such that at least `percentile`
  /// percent of the recorded values are <= v. `percentile` in [0, 100]
  /// (clamped); 0 returns min(), 100 returns max(); 0 when empty.
  [[nodiscard]] std::int64_t ValueAtPercentile(double percentile) const;

  /// Bucket arithmetic, exposed for tests.
  [[nodiscard]] std::size_t BucketIndex(std::int64_t value) const;
  [[nodiscard]] std::int64_t BucketLowest(std::size_t index) const;
  [[nodiscard]] std::int64_t BucketHighest(std::size_t index) const;
  [[nodiscard]] std::size_t bucket_count() const { return counts_.size(); }

 private:
  int sub_bits_;
  std::int64_t sub_count_;  // 2^sub_bits_
  std::int64_t highest_;
  std::vector<std::int64_t> counts_;
  std::int64_t count_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
  std::int64_t clamped_ = 0;
  long double sum_ = 0.0L;
};

}  // namespace locomem::loadgen
