// Bounds that hold a pushing client at bay: half-open gRPC calls without a
// token, more calls per connection than allowed, bodies sent without a token,
// duplicate credentials, a second process on the same ports or database,
// keep-alive latency and the memory service's metrics.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <thread>

#include "cert_fixture.h"
#include "hostile_fixture.h"
#include "raw_h2.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr char kPredict[] = "/locomem.v1.PredictionService/Predict";

long Threads(int pid) {
  return ProcStatusKb(pid, "Threads");
}

// LOCOMEM_HALF_OPEN_CONNECTIONS=N opens N connections of 100 half-open calls
// each (default 20: 2,000 calls; 300 is the 30,000 of docs/RELIABILITY.md).
int HalfOpenConnections() {
  const char* v = std::getenv("LOCOMEM_HALF_OPEN_CONNECTIONS");
  return v != nullptr && std::atoi(v) > 0 ? std::atoi(v) : 20;
}

TEST(Bounds, HalfOpenCallsWithoutATokenHoldNoThread) {
  DeploymentOptions o;
  o.server_yaml = "grpc_max_threads: 128";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const int pid = d->prediction().process->pid();
  // The baseline is a server that has answered: what its first prediction
  // allocates (models, caches, pools) is not the half-open calls' doing.
  ASSERT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-first", "site-a")).ok());
  const long before = Threads(pid);
  const long rss_before = d->PredictionRssKb();
  const int connections = HalfOpenConnections();
  // N connections x 100 calls: HEADERS and no message, no token.
  std::vector<std::unique_ptr<RawH2Connection>> conns;
  std::vector<std::vector<std::uint32_t>> ids(static_cast<std::size_t>(connections));
  long peak = 0, rss_peak = 0;
  for (int c = 0; c < connections; ++c) {
    conns.push_back(RawH2Connection::Open(d->prediction().grpc_port, 65535));
    ASSERT_TRUE(conns.back()) << "connection " << c;
    for (int i = 0; i < 100; ++i)
      ids[static_cast<std::size_t>(c)].push_back(conns.back()->StartCall(kPredict, ""));
    if (c % 20 == 19) {
      peak = std::max(peak, Threads(pid));
      rss_peak = std::max(rss_peak, d->PredictionRssKb());
    }
  }
  int ended = 0;
  for (int c = 0; c < connections; ++c) {
    conns[static_cast<std::size_t>(c)]->Pump(50ms);
    peak = std::max(peak, Threads(pid));
    for (std::uint32_t id : ids[static_cast<std::size_t>(c)]) {
      if (conns[static_cast<std::size_t>(c)]->WaitClosed(id, 5s)) ++ended;
    }
  }
  peak = std::max(peak, Threads(pid));
  rss_peak = std::max(rss_peak, d->PredictionRssKb());
  RecordProperty("calls", connections * 100);
  RecordProperty("threads_before", static_cast<int>(before));
  RecordProperty("threads_peak", static_cast<int>(peak));
  RecordProperty("rss_before_kb", static_cast<int>(rss_before));
  RecordProperty("rss_growth_kb", static_cast<int>(rss_peak - rss_before));
  EXPECT_EQ(ended, connections * 100) << "half-open calls without a token must be refused at once";
  // The REST pool and the workers are there before. The calls are refused on
  // gRPC's callback API, which takes no thread per call: gRPC adds at most
  // the few threads of its own core (the target allows its cap of 128 + 50).
  EXPECT_LE(peak, before + 16) << "threads before " << before;
  EXPECT_LT(rss_peak - rss_before, 100 * 1024) << "RSS grew by " << rss_peak - rss_before << " KiB";
  // A token-holding client is still answered while the connections stay open.
  EXPECT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-ok", "site-a")).ok());
  EXPECT_TRUE(HealthServing(d->prediction().Channel(d->tls())));
}

TEST(Bounds, OneConnectionMayHoldOnlyItsShareOfCalls) {
  DeploymentOptions o;
  o.server_yaml = "grpc_max_concurrent_streams: 20";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  auto conn = RawH2Connection::Open(d->prediction().grpc_port, 65535);
  ASSERT_TRUE(conn);
  conn->Pump(500ms);  // the server's SETTINGS
  ASSERT_TRUE(conn->max_concurrent_streams().has_value()) << "the server announced no stream limit";
  EXPECT_EQ(*conn->max_concurrent_streams(), 20u);
  EXPECT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-ok", "site-a")).ok());
}

TEST(Bounds, ARestBodyWithoutATokenIsRefusedBeforeItIsRead) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-w", "site-a")).ok());
  // Headers only: the answer must not wait for the 31 MB.
  const int fd = ConnectLoopback(d->prediction().http_port);
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(SendAll(fd,
                      "POST /v1/predict HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
                      "Content-Length: 31000000\r\n\r\n"));
  const std::string response = ReadFor(fd, 2s);
  ::close(fd);
  EXPECT_EQ(HttpStatusOf(response), 401) << response.substr(0, 300);

  // 20 clients sending 31 MB each without a token: refused, memory flat.
  const long hwm_before = d->PredictionHwmKb();
  std::vector<std::thread> clients;
  std::atomic<int> unauthorized{0};
  for (int i = 0; i < 20; ++i) {
    clients.emplace_back([&] {
      const int c = ConnectLoopback(d->prediction().http_port);
      if (c < 0) return;
      SendAll(c,
              "POST /v1/predict HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
              "Content-Length: 31000000\r\n\r\n");
      const std::string chunk(1 << 16, ' ');
      for (int k = 0; k < 31000000 / (1 << 16); ++k) {
        pollfd p{c, POLLIN, 0};
        if (::poll(&p, 1, 0) > 0) break;  // answered
        if (!SendAll(c, chunk)) break;
      }
      if (HttpStatusOf(ReadFor(c, 5s)) == 401) ++unauthorized;
      ::close(c);
    });
  }
  for (auto& t : clients) t.join();
  const long growth = d->PredictionHwmKb() - hwm_before;
  RecordProperty("hwm_growth_kb", static_cast<int>(growth));
  EXPECT_EQ(unauthorized.load(), 20);
  EXPECT_LT(growth, 10 * 1024) << "peak RSS grew by " << growth << " KiB";
}

TEST(Bounds, AGrpcMessageWithoutATokenIsNotRead) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  ASSERT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-w", "site-a")).ok());
  const long hwm_before = d->PredictionHwmKb();
  v1::PredictRequest big = Deployment::Event("site-a-big", "site-a");
  big.set_grid(std::string(31u << 20, 'x'));
  std::vector<std::thread> clients;
  std::atomic<int> unauthenticated{0};
  for (int i = 0; i < 20; ++i) {
    clients.emplace_back([&] {
      auto stub = v1::PredictionService::NewStub(d->prediction().Channel(d->tls()));
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + 30s);
      v1::PredictResult out;
      if (stub->Predict(&ctx, big, &out).error_code() == grpc::StatusCode::UNAUTHENTICATED) ++unauthenticated;
    });
  }
  for (auto& t : clients) t.join();
  const long growth = d->PredictionHwmKb() - hwm_before;
  RecordProperty("hwm_growth_kb", static_cast<int>(growth));
  EXPECT_EQ(unauthenticated.load(), 20);
  // Reading the messages would take 20 x 31.5 MiB; with flow-control windows
  // of 64 KiB (server.grpc_bdp_probe: false) gRPC buffers about 1 MiB of them.
  EXPECT_LT(growth, 10 * 1024) << "peak RSS grew by " << growth << " KiB";
}

TEST(Bounds, TwoAuthorizationHeadersAreRefusedOnBothTransports) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  auto http = d->prediction().Http(d->tls());
  ASSERT_TRUE(http);
  httplib::Headers two = {{"Authorization", std::string("Bearer ") + kOpsToken},
                          {"Authorization", "Bearer bad"}};
  auto r = http->Get("/metrics", two);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401) << r->body;
  auto stub = v1::PredictionService::NewStub(d->prediction().Channel(d->tls()));
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", std::string("Bearer ") + kSiteAToken);
  ctx.AddMetadata("authorization", "Bearer bad");
  v1::PredictResult out;
  EXPECT_EQ(stub->Predict(&ctx, Deployment::Event("site-a-dup", "site-a"), &out).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST(Bounds, AModeIsSpelledAlikeOnBothTransports) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  v1::PredictResult first;
  ASSERT_TRUE(
      d->Predict(Caller::kSiteA, Deployment::Event("site-a-fb", "site-a", "site-a-fb-1"), &first).ok());
  v1::FeedbackRequest f;
  f.set_event_id("site-a-fb-1");
  f.set_session_id("site-a-fb");
  f.set_confirmed_mode_name("LEVEL_GROUND_NAVIGATION");
  EXPECT_TRUE(d->Feedback(Caller::kSiteA, f).ok());
  auto rest = d->Rest(
      Caller::kSiteA, "POST", "/v1/feedback",
      R"({"event_id":"site-a-fb-1","session_id":"site-a-fb","confirmed_mode":"LEVEL_GROUND_NAVIGATION"})");
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 200) << rest->body;
  f.set_confirmed_mode_name("level ground");
  EXPECT_EQ(d->Feedback(Caller::kSiteA, f).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  rest = d->Rest(Caller::kSiteA, "POST", "/v1/feedback",
                 R"({"event_id":"site-a-fb-1","session_id":"site-a-fb","confirmed_mode":"level ground"})");
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 400) << rest->body;
}

TEST(Bounds, AKeepAliveRequestIsAsFastAsOneOnANewConnection) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  auto http = d->prediction().Http(d->tls());
  ASSERT_TRUE(http);
  http->set_keep_alive(true);
  ASSERT_TRUE(http->Get("/healthz"));
  std::vector<double> ms;
  for (int i = 0; i < 20; ++i) {
    const auto start = Clock::now();
    auto r = http->Get("/healthz");
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    ASSERT_TRUE(r);
  }
  std::sort(ms.begin(), ms.end());
  RecordProperty("keep_alive_median_us", static_cast<int>(ms[10] * 1000));
  // Nagle + delayed ACK made each kept request wait about 40 ms.
  EXPECT_LT(ms[10], 20) << "median keep-alive /healthz " << ms[10] << " ms";
}

TEST(Bounds, TheMemoryServiceMetricsNeedAToken) {
  DeploymentOptions o;
  o.memory_yaml = "metrics_listen: 127.0.0.1:0\n";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const std::string log = d->memory().Log();
  const auto at = log.find("metrics on 127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << log;
  const int port = std::atoi(log.c_str() + at + 21);
  httplib::Client c("127.0.0.1", port);
  auto anonymous = c.Get("/metrics");
  ASSERT_TRUE(anonymous);
  EXPECT_EQ(anonymous->status, 401) << anonymous->body;
  auto ops = c.Get("/metrics", Bearer(kOpsToken));
  ASSERT_TRUE(ops);
  EXPECT_EQ(ops->status, 200);
  EXPECT_NE(ops->body.find("locomem_memory_stm_sessions"), std::string::npos) << ops->body.substr(0, 500);
}

TEST(Bounds, ASecondProcessOnTheSameDatabaseOrPortsRefusesToStart) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  const std::string dir = MakeTempDir("locomem-second");
  // The memory service's database.
  const std::string db = d->memory().dir + "/ltm.db";
  auto second = ChildProcess::Start(ChildProcess::Options::Command(
      BinaryPath("services/memory/locomem-memory"), {"--listen", "127.0.0.1:0", "--db", db}, dir + "/m.log"));
  ASSERT_TRUE(second);
  const auto code = second->Wait(20s);
  ASSERT_TRUE(code.has_value()) << "the second memory service kept running";
  EXPECT_NE(*code, 0);
  EXPECT_NE(second->Log().find("in use by process " + std::to_string(d->memory().process->pid())),
            std::string::npos)
      << second->Log();
  // The prediction service's ports.
  auto third = ChildProcess::Start(ChildProcess::Options::Command(
      BinaryPath("services/prediction/locomem-prediction"),
      {"--listen", d->prediction().grpc_address(), "--http-listen",
       "127.0.0.1:" + std::to_string(d->prediction().http_port), "--db", dir + "/p.db"},
      dir + "/p.log"));
  ASSERT_TRUE(third);
  const auto pcode = third->Wait(20s);
  ASSERT_TRUE(pcode.has_value()) << "the second prediction service kept running";
  EXPECT_NE(*pcode, 0) << third->Log();
}

}  // namespace
}  // namespace locomem::testing
