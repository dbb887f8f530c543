#include "locomem/loadgen/histogram.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace locomem::loadgen {

Histogram::Histogram(int sub_bucket_bits, std::int64_t highest_trackable)
    : sub_bits_(std::clamp(sub_bucket_bits, 1, 16)), sub_count_(std::int64_t{1} << sub_bits_) {
  highest_ = std::max(highest_trackable, sub_count_);
  counts_.assign(BucketIndex(highest_) + 1, 0);
}

std::size_t Histogram::BucketIndex(std::int64_t value) const {
  const std::int64_t v = std::clamp<std::int64_t>(value, 0, highest_);
  if (v < sub_count_) return static_cast<std::size_t>(v);
  // 2^e <= v < 2^(e+1), e >= sub_bits_: bucket width 2^(e - sub_bits_).
  const int e = std::bit_width(static_cast<std::uint64_t>(v)) - 1;
  const int shift = e - sub_bits_;
  const std::int64_t sub = (v - (std::int64_t{1} << e)) >> shift;
  return static_cast<std::size_t>(sub_count_ + static_cast<std::int64_t>(shift) * sub_count_ + sub);
}

std::int64_t Histogram::BucketLowest(std::size_t index) const {
  const auto i = static_cast<std::int64_t>(index);
  if (i < sub_count_) return i;
  const std::int64_t shift = (i - sub_count_) / sub_count_;
  const std::int64_t sub = (i - sub_count_) % sub_count_;
  const int e = static_cast<int>(shift) + sub_bits_;
  return (std::int64_t{1} << e) + (sub << shift);
}

std::int64_t Histogram::BucketHighest(std::size_t index) const {
  const auto i = static_cast<std::int64_t>(index);
  if (i < sub_count_) return i;
  const std::int64_t shift = (i - sub_count_) / sub_count_;
  return BucketLowest(index) + (std::int64_t{1} << shift) - 1;
}

void Histogram::Record(std::int64_t value) {
  if (value < 0) value = 0;
  if (value > highest_) {
    ++clamped_;
    value = highest_;
  }
  ++counts_[BucketIndex(value)];
  if (count_ == 0 || value < min_) min_ = value;
  if (count_ == 0 || value > max_) max_ = value;
  ++count_;
  sum_ += static_cast<long double>(value);
}

void Histogram::Merge(const Histogram& other) {
  if (other.count_ == 0) return;
  if (other.sub_bits_ == sub_bits_ && other.highest_ == highest_) {
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
  } else {
    // Different layouts: move each bucket's count to where its top value lands.
    for (std::size_t i = 0; i < other.counts_.size(); ++i) {
      if (other.counts_[i] != 0) counts_[BucketIndex(other.BucketHighest(i))] += other.counts_[i];
    }
  }
  if (count_ == 0 || other.min_ < min_) min_ = other.min_;
  if (count_ == 0 || other.max_ > max_) max_ = other.max_;
  count_ += other.count_;
  clamped_ += other.clamped_;
  sum_ += other.sum_;
}

void Histogram::Reset() {
  std::fill(counts_.begin(), counts_.end(), 0);
  count_ = min_ = max_ = clamped_ = 0;
  sum_ = 0.0L;
}

double Histogram::mean() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ / static_cast<long double>(count_));
}

std::int64_t Histogram::ValueAtPercentile(double percentile) const {
  if (count_ == 0) return 0;
  if (!(percentile > 0.0)) return min_;  // also catches NaN
  if (percentile >= 100.0) return max_;
  // Rank of the value (1-based): the smallest r with r >= p% of count.
  // The epsilon keeps 99.9% of 1000 at rank 999 despite binary rounding.
  const double exact = percentile / 100.0 * static_cast<double>(count_);
  const auto rank = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(exact - 1e-9)));
  std::int64_t seen = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    seen += counts_[i];
    if (seen >= rank) return std::clamp(BucketHighest(i), min_, max_);
  }
  return max_;
}

}  // namespace locomem::loadgen
