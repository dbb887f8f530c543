// Clients that push: a stream whose reader stops (zero HTTP/2 window), and a
// backlog that outlives its decision budget. Checks that other tenants are
// still answered, that the stalled stream is cancelled with its metric, and
// that readiness reports the backlog.
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>

#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "hostile_fixture.h"
#include "raw_h2.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

constexpr char kStreamPredict[] = "/locomem.v1.PredictionService/StreamPredict";

v1::PredictRequest SmallEvent(const std::string& session, const std::string& ns, double offset = 0) {
  v1::PredictRequest r = Deployment::Event(session, ns, "", offset);
  static const std::string grid = SmallGridJpeg();  // rendering one takes tens of milliseconds
  r.set_grid(grid);
  return r;
}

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
      ADD_FAILURE() << "the server took no more events after " << i;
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

TEST(Overload, ReadinessIsWithdrawnWhileEventsWaitPastTheirBudget) {
  DeploymentOptions o;
  o.server_yaml = "workers: 1\ndecision_budget_ms: 20";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  ASSERT_EQ(ReadyzStatus(*d), 200);
  auto channel = d->prediction().Channel(d->tls());
  auto stub = v1::PredictionService::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", std::string("Bearer ") + kSiteAToken);
  auto stream = stub->StreamPredict(&ctx);
  std::thread writer([&] {
    for (int i = 0; i < 200; ++i) {
      const v1::PredictRequest r = Deployment::Event("site-a-backlog", "site-a", "", i * 1e-3);
      if (!stream->Write(r)) break;
    }
    stream->WritesDone();
  });
  // The backlog on one worker waits past 50 ms: readiness and gRPC health say so.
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
  v1::PredictResult r;
  int results = 0;
  while (stream->Read(&r)) ++results;
  writer.join();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(results, 200);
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

}  // namespace
}  // namespace locomem::testing
