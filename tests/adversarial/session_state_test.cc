// Per-session state under many distinct session ids: the pipeline's tables
// forget sessions idle past the STM idle-eviction time (locomem_sessions
// gauge back to 0), and a returning id starts with the base threshold.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

constexpr int kSessions = 20000;
constexpr int kIdleSeconds = 2;

TEST(SessionState, TwentyThousandIdleSessionsLeaveNothingBehind) {
  DeploymentOptions o;
  o.prediction_memory_yaml = "stm: {idle_eviction_seconds: " + std::to_string(kIdleSeconds) + "}";
  o.memory_yaml = "stm: {idle_eviction_seconds: " + std::to_string(kIdleSeconds) + "}\n";
  o.server_yaml = "workers: 2";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);

  // A returning worker: 20 events raise its threshold above the base.
  v1::PredictResult r;
  for (int i = 0; i < 20; ++i) {
    v1::PredictRequest e = Deployment::Event("site-a-back", "site-a", "", i * 0.01);
    ASSERT_TRUE(d->Predict(Caller::kSiteA, e, &r).ok());
  }
  EXPECT_NEAR(r.threshold(), 0.35 + 0.19, 1e-9);

  // 20,000 distinct sessions, one event each, NoMem, small frames, over four
  // streams: the attack is about session ids, not images.
  const std::string tiny = SmallGridJpeg();
  std::atomic<int> failed{0};
  std::mutex error_mu;
  std::string first_error;
  std::vector<std::thread> clients;
  auto channel = d->prediction().Channel(d->tls());
  for (int c = 0; c < 4; ++c) {
    clients.emplace_back([&, c] {
      auto stub = v1::PredictionService::NewStub(channel);
      auto ctx = CallContext(kSiteAToken);
      ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(150));
      auto stream = stub->StreamPredict(ctx.get());
      // At most 64 events in flight per stream: the server's queue bound
      // (server.max_pending) is not what this test is about.
      std::atomic<int> answered{0};
      std::thread reader([&] {
        v1::PredictResult res;
        while (stream->Read(&res)) {
          ++answered;
          if (res.has_error()) {
            ++failed;
            std::lock_guard lock(error_mu);
            if (first_error.empty()) first_error = res.error().message();
          }
        }
      });
      int written = 0;
      for (int i = c; i < kSessions; i += 4) {
        while (written - answered.load() >= 64) std::this_thread::sleep_for(std::chrono::microseconds(200));
        ++written;
        v1::PredictRequest e;
        e.set_session_id("site-a-w" + std::to_string(i));
        e.set_namespace_("site-a");
        e.set_timestamp(UnixNow());
        e.set_command("walk straight ahead");
        e.set_grid(tiny);
        e.set_condition(v1::NO_MEM);
        if (!stream->Write(e)) break;
      }
      stream->WritesDone();
      reader.join();
      const grpc::Status s = stream->Finish();
      if (!s.ok()) ++failed;
    });
  }
  for (auto& t : clients) t.join();
  ASSERT_EQ(failed.load(), 0) << first_error;
  const auto busy = d->Metric("locomem_sessions{table=\"pipeline\"}");
  ASSERT_TRUE(busy);
  // Sessions idle for 2 s are already gone while the others still arrive:
  // the gauge holds about the last two seconds' worth.
  EXPECT_GT(*busy, 0) << "the gauge does not count the sessions";
  EXPECT_LE(*busy, kSessions + 1);
  RecordProperty("sessions_gauge_at_end_of_burst", static_cast<int>(*busy));
  const long rss_busy = d->PredictionRssKb();

  std::this_thread::sleep_for(std::chrono::seconds(kIdleSeconds + 1));
  EXPECT_EQ(d->Metric("locomem_sessions{table=\"pipeline\"}"), std::optional<double>(0.0));
  RecordProperty("rss_kb_with_20000_sessions", static_cast<int>(rss_busy));

  // The returning id starts afresh, as its (evicted) STM does.
  ASSERT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-back", "site-a", "", 0), &r).ok());
  EXPECT_NEAR(r.threshold(), 0.35, 1e-9);
}

}  // namespace
}  // namespace locomem::testing
