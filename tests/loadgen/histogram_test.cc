#include "locomem/loadgen/histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace locomem::loadgen {
namespace {

// Relative bucket width of the default layout (2^-7).
constexpr double kRel = 1.0 / 128.0;

TEST(Histogram, EmptyReportsZero) {
  Histogram h;
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.ValueAtPercentile(50), 0);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), 0);
  EXPECT_DOUBLE_EQ(h.mean(), 0.0);
}

TEST(Histogram, SmallValuesAreExact) {
  Histogram h;
  for (int v = 1; v <= 100; ++v) h.Record(v);
  EXPECT_EQ(h.ValueAtPercentile(50), 50);
  EXPECT_EQ(h.ValueAtPercentile(90), 90);
  EXPECT_EQ(h.ValueAtPercentile(99), 99);
  EXPECT_EQ(h.ValueAtPercentile(100), 100);
  EXPECT_EQ(h.ValueAtPercentile(0), 1);
  EXPECT_DOUBLE_EQ(h.mean(), 50.5);
}

TEST(Histogram, BucketsCoverEveryValueOnceWithBoundedWidth) {
  Histogram h(7, 1 << 20);
  std::size_t expected = 0;
  for (std::int64_t v = 0; v <= (1 << 20); ++v) {
    const std::size_t b = h.BucketIndex(v);
    ASSERT_GE(b, expected);  // monotone
    ASSERT_LE(b, expected + 1);
    expected = b;
    ASSERT_LE(h.BucketLowest(b), v);
    ASSERT_GE(h.BucketHighest(b), v);
    const double width = static_cast<double>(h.BucketHighest(b) - h.BucketLowest(b) + 1);
    ASSERT_LE(width, std::max(1.0, kRel * static_cast<double>(h.BucketLowest(b))) + 1e-9) << v;
  }
  EXPECT_EQ(h.bucket_count(), h.BucketIndex(1 << 20) + 1);
}

TEST(Histogram, UniformDistributionPercentilesWithinBucketError) {
  Histogram h;
  for (std::int64_t v = 1; v <= 1'000'000; ++v) h.Record(v);
  for (double p : {10.0, 50.0, 90.0, 99.0, 99.9}) {
    const double exact = p / 100.0 * 1'000'000;
    const auto got = static_cast<double>(h.ValueAtPercentile(p));
    EXPECT_GE(got, exact) << p;  // never understates
    EXPECT_LE(got, exact * (1 + kRel)) << p;
  }
  EXPECT_EQ(h.ValueAtPercentile(100), 1'000'000);
  EXPECT_EQ(h.max(), 1'000'000);
}

TEST(Histogram, ExponentialDistributionMatchesSortedSample) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> dist(1.0 / 5000.0);  // mean 5 ms in microseconds
  std::vector<std::int64_t> values;
  Histogram h;
  for (int i = 0; i < 200'000; ++i) {
    const auto v = static_cast<std::int64_t>(dist(rng));
    values.push_back(v);
    h.Record(v);
  }
  std::sort(values.begin(), values.end());
  for (double p : {50.0, 90.0, 99.0, 99.9}) {
    const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * values.size())) - 1;
    const auto exact = static_cast<double>(values[rank]);
    const auto got = static_cast<double>(h.ValueAtPercentile(p));
    EXPECT_GE(got, exact) << p;
    EXPECT_LE(got, exact * (1 + kRel) + 1) << p;
  }
  // Analytic quantile of the exponential as a sanity check of the sampling: -ln(1-p) * mean.
  EXPECT_NEAR(static_cast<double>(h.ValueAtPercentile(50)), std::log(2.0) * 5000.0, 5000.0 * 0.03);
}

TEST(Histogram, BimodalTailIsVisibleAtP99) {
  Histogram h;
  for (int i = 0; i < 985; ++i) h.Record(1000);    // 1 ms
  for (int i = 0; i < 15; ++i) h.Record(200'000);  // 200 ms: 1.5 % of events
  EXPECT_LE(h.ValueAtPercentile(98), 1000 * (1 + kRel));
  EXPECT_GE(h.ValueAtPercentile(99), 200'000);
  EXPECT_EQ(h.ValueAtPercentile(99.9), 200'000);  // capped at the exact max
}

TEST(Histogram, P999OfThousandValuesIsTheSecondLargest) {
  Histogram h;
  for (int v = 1; v <= 1000; ++v) h.Record(v);
  // 99.9 % of 1000 = rank 999 exactly (no rounding up to rank 1000); 999 and
  // 1000 fall in different buckets ([996, 999] and [1000, 1003]).
  EXPECT_EQ(h.ValueAtPercentile(99.9), 999);
}

TEST(Histogram, ClampsOutOfRangeValues) {
  Histogram h(7, 1 << 16);
  h.Record(-5);
  h.Record(std::int64_t{1} << 30);
  EXPECT_EQ(h.count(), 2);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), 1 << 16);
  EXPECT_EQ(h.clamped(), 1);
}

TEST(Histogram, MergeEqualsRecordingEverything) {
  Histogram a, b, all;
  for (int v = 1; v <= 5000; ++v) {
    (v % 2 ? a : b).Record(v * 7);
    all.Record(v * 7);
  }
  a.Merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
  EXPECT_DOUBLE_EQ(a.mean(), all.mean());
  for (double p : {1.0, 50.0, 99.0, 99.9}) EXPECT_EQ(a.ValueAtPercentile(p), all.ValueAtPercentile(p));
  a.Reset();
  EXPECT_EQ(a.count(), 0);
  EXPECT_EQ(a.ValueAtPercentile(50), 0);
}

}  // namespace
}  // namespace locomem::loadgen
