// Clients that push: a stream whose reader stops (zero HTTP/2 window), and a
// backlog that outlives its decision budget. Checks that other tenants are
// still answered, that the stalled stream is cancelled with its metric, and
// that readiness reports the backlog.
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "hostile_fixture.h"
#include "raw_h2.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

constexpr char kStreamPredict[] = "/locomem.v1.PredictionService/StreamPredict";

int ReadyzStatus(Deployment& d, std::string* body = nullptr) {
  auto r = d.Rest(Caller::kAnonymous, "GET", "/readyz");
  if (!r) return -1;
  if (body != nullptr) *body = r->body;
  return r->status;
}

bool Closed(const RawH2Connection& conn, std::uint32_t id) {
  return conn.stream(id).ended || conn.stream(id).reset;
}

// One StreamPredict of `events` small events over `sessions` sessions of site A on a
// connection that grants the server no window: the server can write no result.
struct StalledStream {
  std::unique_ptr<RawH2Connection> conn;
  std::uint32_t id = 0;
};

StalledStream OpenStalledStream(Deployment& d, int events, int sessions) {
  StalledStream s;
  s.conn = RawH2Connection::Open(d.prediction().grpc_port, /*initial_window=*/0);
  if (!s.conn) return s;
  s.id = s.conn->StartCall(kStreamPredict, kSiteAToken);
  for (int i = 0; i < events; ++i) {
    const v1::PredictRequest r =
        SmallEvent("site-a-stall-" + std::to_string(i % sessions), "site-a", i * 1e-3);
    if (!s.conn->SendMessage(s.id, r.SerializeAsString(), /*end_stream=*/false)) {
      // The server may cancel the stream before it takes them all (its result
      // queue is full); it grants no window beyond what it reads, so a stream
      // it has not closed must take them.
      if (!Closed(*s.conn, s.id)) ADD_FAILURE() << "the server took no more events after " << i;
      break;
    }
  }
  return s;
}

TEST(Overload, AStreamThatIsNotReadStopsNoOtherCallAndIsCancelled) {
  DeploymentOptions o;
  o.server_yaml = "stream_stall_timeout_ms: 15000\nstream_max_queued_results: 4096";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->Predict(Caller::kSiteB, SmallEvent("site-b-warm", "site-b")).ok());

  StalledStream stalled = OpenStalledStream(*d, 400, 8);
  ASSERT_TRUE(stalled.conn);
  // While the stream is open and unread, other sessions are answered.
  for (int i = 0; i < 6; ++i) {
    auto stub = v1::PredictionService::NewStub(d->prediction().Channel(d->tls()));
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", std::string("Bearer ") + kSiteBGatewayToken);
    ctx.set_deadline(std::chrono::system_clock::now() + 4s);
    v1::PredictResult out;
    const grpc::Status s =
        stub->Predict(&ctx, SmallEvent("site-b-other-" + std::to_string(i), "site-b"), &out);
    EXPECT_TRUE(s.ok()) << "unary call " << i << " during the stalled stream: " << s.error_message();
  }
  const std::string json =
      "{\"namespace\":\"site-b\"," + PredictJsonFor("site-b-rest", UnixNow(), Mode::kLevelGround).substr(1);
  auto rest = d->Rest(Caller::kSiteB, "POST", "/v1/predict", json);
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 200) << rest->body;
  stalled.conn->Pump(10ms);
  EXPECT_FALSE(Closed(*stalled.conn, stalled.id)) << "cancelled before the stall timeout";

  // The stalled stream is cancelled once its write has waited past the timeout:
  // the server ends it (trailers or a reset), without a single result.
  EXPECT_TRUE(stalled.conn->WaitClosed(stalled.id, 30s)) << "the stalled stream was never cancelled";
  EXPECT_EQ(stalled.conn->stream(stalled.id).data_bytes, 0u);
  EXPECT_EQ(d->Metric("locomem_streams_cancelled_total{reason=\"stalled\"}").value_or(0), 1);
  EXPECT_EQ(ReadyzStatus(*d), 200);
}

// Other sessions' unary latencies (ms) over `seconds`: 4 callers of site B,
// one call each every 50 ms.
std::vector<double> OtherSessionsLatencies(Deployment& d, int seconds, const std::string& prefix) {
  std::mutex mu;
  std::vector<double> ms;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&, c] {
      auto stub = v1::PredictionService::NewStub(d.prediction().Channel(d.tls()));
      for (int i = 0; std::chrono::steady_clock::now() < until; ++i) {
        grpc::ClientContext ctx;
        ctx.AddMetadata("authorization", std::string("Bearer ") + kSiteBGatewayToken);
        ctx.set_deadline(std::chrono::system_clock::now() + 5s);
        v1::PredictResult out;
        const auto start = std::chrono::steady_clock::now();
        const grpc::Status st = stub->Predict(
            &ctx, SmallEvent("site-b-" + prefix + std::to_string(c) + "-" + std::to_string(i), "site-b"),
            &out);
        const double took =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        {
          std::lock_guard lock(mu);
          ms.push_back(st.ok() ? took : 1e9);  // a failed call counts as the worst
        }
        std::this_thread::sleep_for(50ms);
      }
    });
  }
  for (auto& t : callers) t.join();
  return ms;
}

double P99(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, v.size() * 99 / 100)];
}

// A measurement, not a check (timings are not asserted): other sessions'
// unary p99 without, then beside, a zero-window stream held open for
// LOCOMEM_ZERO_WINDOW_SECONDS (docs/RELIABILITY.md, Overload).
TEST(Overload, MeasureOtherSessionsBesideAZeroWindowStream) {
  const char* env = std::getenv("LOCOMEM_ZERO_WINDOW_SECONDS");
  if (env == nullptr || std::atoi(env) <= 0) GTEST_SKIP() << "a measurement: set LOCOMEM_ZERO_WINDOW_SECONDS";
  const int seconds = std::atoi(env);
  DeploymentOptions o;
  o.server_yaml = "stream_stall_timeout_ms: " + std::to_string((seconds + 30) * 1000) +
                  "\nstream_max_queued_results: 4096";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->Predict(Caller::kSiteB, SmallEvent("site-b-warm", "site-b")).ok());
  const double alone = P99(OtherSessionsLatencies(*d, seconds, "alone-"));
  StalledStream stalled = OpenStalledStream(*d, 400, 8);
  ASSERT_TRUE(stalled.conn);
  const std::vector<double> beside_ms = OtherSessionsLatencies(*d, seconds, "beside-");
  const double beside = P99(beside_ms);
  stalled.conn->Pump(10ms);
  const bool still_open = !Closed(*stalled.conn, stalled.id);
  RecordProperty("p99_alone_ms", std::to_string(alone));
  RecordProperty("p99_beside_ms", std::to_string(beside));
  RecordProperty("calls_beside", static_cast<int>(beside_ms.size()));
  std::printf(
      "other sessions' unary p99: %.2f ms alone, %.2f ms beside the stream held %d s (%zu calls); "
      "stream still open: %s\n",
      alone, beside, seconds, beside_ms.size(), still_open ? "yes" : "no");
  EXPECT_TRUE(still_open) << "the stream was cancelled before its stall timeout";
}

TEST(Overload, AStreamWhoseResultsPileUpIsCancelledWhenItsQueueIsFull) {
  DeploymentOptions o;
  o.server_yaml = "stream_stall_timeout_ms: 600000\nstream_max_queued_results: 16";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  StalledStream stalled = OpenStalledStream(*d, 64, 4);
  ASSERT_TRUE(stalled.conn);
  EXPECT_TRUE(stalled.conn->WaitClosed(stalled.id, 20s)) << "the stream was never cancelled";
  EXPECT_EQ(d->Metric("locomem_streams_cancelled_total{reason=\"queue_full\"}").value_or(0), 1);
  EXPECT_TRUE(d->Predict(Caller::kSiteB, SmallEvent("site-b-after", "site-b")).ok());
}

// Streams `events` events of site A (one session each) and reads every result.
std::vector<v1::PredictResult> StreamAll(Deployment& d, int events, const std::string& prefix) {
  // Built before the stream opens: rendering a grid takes tens of milliseconds.
  const v1::PredictRequest first = Deployment::Event(prefix + "0", "site-a");
  std::vector<v1::PredictRequest> requests;
  for (int i = 0; i < events; ++i) {
    v1::PredictRequest r = first;
    r.set_session_id(prefix + std::to_string(i));
    r.set_timestamp(first.timestamp() + i * 1e-3);
    requests.push_back(std::move(r));
  }
  return StreamEvents(d, Caller::kSiteA, requests);
}

double QueueMs(const v1::PredictResult& r) {
  return StageMs(r, "queue");
}

TEST(Overload, ReadinessIsWithdrawnWhileEventsWaitPastTheirBudget) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 20\noverload_action: queue";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  ASSERT_EQ(ReadyzStatus(*d), 200);
  auto channel = d->prediction().Channel(d->tls());
  // 200 events of as many sessions in one burst: the backlog waits past 20 ms.
  std::vector<v1::PredictResult> results;
  std::thread flood([&] { results = StreamAll(*d, 200, "site-a-backlog-"); });
  // Readiness and gRPC health say so while it lasts.
  bool withdrawn = false, health_not_serving = false;
  std::string body;
  auto health = grpc::health::v1::Health::NewStub(channel);
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < until && !(withdrawn && health_not_serving)) {
    if (!withdrawn && ReadyzStatus(*d, &body) == 503)
      withdrawn = body.find("overloaded") != std::string::npos;
    grpc::ClientContext hc;
    grpc::health::v1::HealthCheckRequest hreq;
    grpc::health::v1::HealthCheckResponse hresp;
    if (health->Check(&hc, hreq, &hresp).ok() &&
        hresp.status() == grpc::health::v1::HealthCheckResponse::NOT_SERVING)
      health_not_serving = true;
    std::this_thread::sleep_for(10ms);
  }
  flood.join();
  EXPECT_EQ(results.size(), 200u);
  EXPECT_TRUE(withdrawn) << "/readyz never said overloaded; last body " << body;
  EXPECT_TRUE(health_not_serving) << "gRPC health never said NOT_SERVING";
  // Once the backlog is gone the instance is ready again.
  bool ready = false;
  for (int i = 0; i < 100 && !ready; ++i) {
    ready = ReadyzStatus(*d) == 200;
    if (!ready) std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(ready);
  EXPECT_TRUE(HealthServing(channel));
}

TEST(Overload, AnEventThatCannotStartWithinItsBudgetIsShedNotQueued) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 100";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const auto results = StreamAll(*d, 150, "site-a-shed-");
  ASSERT_EQ(results.size(), 150u);
  int answered = 0, shed = 0;
  for (const auto& r : results) {
    if (!r.has_error()) {
      ++answered;
      // Every answered event started within its budget.
      EXPECT_LE(QueueMs(r), 105) << r.event_id();
    } else if (r.error().code() == static_cast<int>(StatusCode::kResourceExhausted)) {
      ++shed;
      EXPECT_NE(r.error().message().find("decision budget"), std::string::npos) << r.error().message();
    } else {
      ADD_FAILURE() << r.error().status() << ": " << r.error().message();
    }
  }
  RecordProperty("answered", answered);
  RecordProperty("shed", shed);
  EXPECT_GT(answered, 0);
  EXPECT_GT(shed, 0) << "a burst 10x the budget was queued instead of shed";
  const double shed_metric = d->Metric("locomem_events_shed_total{reason=\"would_start_late\"}").value_or(0) +
                             d->Metric("locomem_events_shed_total{reason=\"started_late\"}").value_or(0);
  EXPECT_EQ(shed_metric, shed);
  // Once the burst is over, events are answered again.
  EXPECT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-after", "site-a")).ok());
}

TEST(Overload, OneStreamOrOnePrincipalCannotTakeTheWholeQueue) {
  DeploymentOptions o;
  o.server_yaml = "stream_max_outstanding_events: 8\nmax_outstanding_per_principal: 12";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  std::atomic<bool> done{false};
  int other_ok = 0, other_calls = 0;
  std::thread other([&] {
    // Another tenant's unary calls on its own sessions while site A floods.
    while (!done.load()) {
      ++other_calls;
      if (d->Predict(Caller::kSiteB, SmallEvent("site-b-calm-" + std::to_string(other_calls), "site-b")).ok())
        ++other_ok;
    }
  });
  const auto results = StreamAll(*d, 200, "site-a-flood-");
  done = true;
  other.join();
  ASSERT_EQ(results.size(), 200u);
  int capped = 0;
  for (const auto& r : results) {
    if (r.has_error() && r.error().code() == static_cast<int>(StatusCode::kResourceExhausted)) ++capped;
  }
  EXPECT_GT(capped, 0);
  EXPECT_EQ(other_ok, other_calls) << "the other tenant's calls were refused during the flood";
  EXPECT_GT(d->Metric("locomem_events_shed_total{reason=\"stream_cap\"}").value_or(0) +
                d->Metric("locomem_events_shed_total{reason=\"principal_cap\"}").value_or(0),
            0);
}

}  // namespace
}  // namespace locomem::testing
