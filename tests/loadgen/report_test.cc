#include "locomem/loadgen/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "locomem/loadgen/rss.h"

namespace locomem::loadgen {
namespace {

Slot MeasuredSlot(std::int64_t k, bool measured = true) {
  Slot s;
  s.index = k;
  s.measured = measured;
  return s;
}

TEST(Recorder, CountsOutcomesAndMeasuresOnlyAfterWarmup) {
  Recorder rec;
  Outcome ok;
  ok.ok = true;
  Outcome refined = ok;
  refined.refined = true;
  Outcome degraded = ok;
  degraded.degraded = true;
  Outcome unavailable;
  unavailable.error = "UNAVAILABLE";
  unavailable.message = "memory down";
  for (int i = 0; i < 4; ++i) rec.OnSent(0.5);
  rec.OnSent(3.0);
  rec.OnDone(MeasuredSlot(0, false), ok, 99'000, 99'000, 0.5);  // warm-up: counted, not measured
  rec.OnDone(MeasuredSlot(1), refined, 10'000, 10'000, 2.0);
  rec.OnDone(MeasuredSlot(2), degraded, 20'000, 5'000, 2.5);
  rec.OnDone(MeasuredSlot(3), unavailable, 1'000, 1'000, 3.0);
  rec.OnDone(MeasuredSlot(4), unavailable, 9'000, 500, 3.0);  // waited 8.5 ms for its session
  rec.OnLateRevision();

  Report r;
  rec.Fill(r, /*warmup_s=*/1.0);
  EXPECT_EQ(r.sent, 5);
  EXPECT_EQ(r.completed, 5);
  EXPECT_EQ(r.ok, 3);
  EXPECT_EQ(r.refined, 1);
  EXPECT_EQ(r.degraded, 1);
  EXPECT_EQ(r.revisions, 1);
  EXPECT_EQ(r.errors.at("UNAVAILABLE"), 2);
  EXPECT_EQ(r.error_examples.at("UNAVAILABLE"), "memory down");
  EXPECT_EQ(r.measured_ok, 2);
  EXPECT_EQ(r.measured_errors, 2);
  EXPECT_DOUBLE_EQ(r.measured_window_s, 2.0);  // from 1.0 (end of warm-up) to 3.0
  EXPECT_DOUBLE_EQ(r.throughput_eps, 1.0);
  EXPECT_DOUBLE_EQ(r.max_send_lag_ms, 3.0);
  EXPECT_EQ(r.latency.count, 2);
  EXPECT_NEAR(r.latency.max_ms, 20.0, 1e-9);
  EXPECT_NEAR(r.latency.min_ms, 10.0, 1e-9);
  EXPECT_EQ(r.error_latency.count, 2);  // the two UNAVAILABLE answers, from their due times
  EXPECT_NEAR(r.error_latency.max_ms, 9.0, 1e-9);
  EXPECT_EQ(r.error_call_latency.count, 2);  // and from their calls
  EXPECT_NEAR(r.error_call_latency.max_ms, 1.0, 1e-9);
  EXPECT_NEAR(r.error_call_latency.min_ms, 0.5, 1e-9);
}

TEST(ReportJson, HasTheDocumentedShape) {
  Report r;
  r.config = {{"sessions", 3}};
  r.scheduled = 10;
  r.sent = 10;
  r.completed = 9;
  r.ok = 8;
  r.unfinished = 1;
  r.errors["DEADLINE_EXCEEDED"] = 1;
  r.latency.p50_ms = 1.5;
  r.latency.count = 8;
  nlohmann::json j = ToJson(r);
  for (const char* key :
       {"config", "scheduled", "sent", "completed", "ok", "unfinished", "errors", "error_examples",
        "degraded", "refined", "revisions", "measured", "latency_ms", "max_send_lag_ms", "elapsed_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"ok", "errors", "window_s", "throughput_eps", "offered_rate_eps"}) {
    EXPECT_TRUE(j["measured"].contains(key)) << key;
  }
  for (const char* key : {"count", "min", "mean", "p50", "p90", "p99", "p99_9", "max"}) {
    ASSERT_TRUE(j["latency_ms"].contains(key)) << key;
    EXPECT_TRUE(j["latency_ms"][key].is_number()) << key;
    for (const char* summary : {"error_latency_ms", "error_call_latency_ms"}) {
      ASSERT_TRUE(j[summary].contains(key)) << summary << "." << key;
      EXPECT_TRUE(j[summary][key].is_number()) << summary << "." << key;
    }
  }
  EXPECT_EQ(j["errors"]["DEADLINE_EXCEEDED"], 1);
  EXPECT_EQ(j["config"]["sessions"], 3);
  EXPECT_DOUBLE_EQ(j["latency_ms"]["p50"].get<double>(), 1.5);
  EXPECT_FALSE(j.contains("rss_kb"));  // only with --server-pid

  r.rss = RssReport{100, 200, 210, 220, {{0.0, 100}, {1.0, 220}}};
  j = ToJson(r);
  ASSERT_TRUE(j.contains("rss_kb"));
  EXPECT_EQ(j["rss_kb"]["start"], 100);
  EXPECT_EQ(j["rss_kb"]["after_warmup"], 200);
  EXPECT_EQ(j["rss_kb"]["end"], 210);
  EXPECT_EQ(j["rss_kb"]["max"], 220);
  ASSERT_EQ(j["rss_kb"]["samples"].size(), 2u);
  EXPECT_EQ(j["rss_kb"]["samples"][1][1], 220);
  // The text form names the same figures.
  const std::string text = ToText(r);
  EXPECT_NE(text.find("p99"), std::string::npos);
  EXPECT_NE(text.find("DEADLINE_EXCEEDED"), std::string::npos);
  EXPECT_NE(text.find("RSS"), std::string::npos);
}

TEST(Rss, ParsesProcStatus) {
  const std::string text = "Name:\tlocomem\nVmPeak:\t  20000 kB\nVmRSS:\t   12345 kB\nThreads:\t4\n";
  auto kb = ParseVmRssKb(text);
  ASSERT_TRUE(kb.ok()) << kb.status().ToString();
  EXPECT_EQ(*kb, 12345);
  EXPECT_FALSE(ParseVmRssKb("Name:\tx\n").ok());
  EXPECT_FALSE(ParseVmRssKb("VmRSS:\t12 MB\n").ok());
}

TEST(Rss, ReadsThisProcessAndRejectsMissingOnes) {
  auto self = ReadVmRssKb(static_cast<int>(getpid()));
  ASSERT_TRUE(self.ok()) << self.status().ToString();
  EXPECT_GT(*self, 0);
  auto missing = ReadVmRssKb(999'999'999);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

TEST(Rss, SamplerReportsStartWarmupEnd) {
  RssSampler sampler(static_cast<int>(getpid()), std::chrono::steady_clock::now(),
                     std::chrono::milliseconds(10));
  sampler.MarkWarmupDone();
  const RssReport r = sampler.Stop();
  EXPECT_GT(r.start_kb, 0);
  EXPECT_GT(r.after_warmup_kb, 0);
  EXPECT_GT(r.end_kb, 0);
  EXPECT_GE(r.max_kb, r.start_kb);
  EXPECT_GE(r.samples.size(), 3u);
}

}  // namespace
}  // namespace locomem::loadgen
