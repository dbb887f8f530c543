// The shipped haproxy config (deploy/haproxy/haproxy.cfg) in front of two
// real locomem-prediction replicas on loopback: `haproxy -c` accepts the
// file; gRPC Predict (HTTP/2 end to end) and REST predict through haproxy
// reach both replicas; after kill -9 of one, haproxy's /readyz checks take it
// out and every call is answered by the survivor; an overloaded replica
// (/readyz 503) is taken out until it has caught up.
//
// The config is the shipped file itself: its addresses and ports come from
// the environment (LOCOMEM_PRED*_*, LOCOMEM_LB_*), which the test points at
// free loopback ports. haproxy is installed by deploy/install-deps.sh: the
// tests skip without it, and fail instead under CI (CI or LOCOMEM_CI set).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cert_fixture.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "service_launch.h"
#include "support/installed.h"
#include "support/ports.h"

namespace locomem::testing {
namespace {

const std::string kShippedConfig = std::string(LOCOMEM_SOURCE_DIR) + "/deploy/haproxy/haproxy.cfg";

std::string HaproxyPath() {
  for (const char* p : {"/usr/sbin/haproxy", "/usr/bin/haproxy", "/usr/local/sbin/haproxy"})
    if (access(p, X_OK) == 0) return p;
  return {};
}

#define REQUIRE_HAPROXY()                           \
  LOCOMEM_REQUIRE_INSTALLED(!HaproxyPath().empty(), \
                            "haproxy is not installed (deploy/install-deps.sh installs it)")

TEST(LoadBalancerConfig, HaproxyAcceptsTheShippedFile) {
  REQUIRE_HAPROXY();
  const std::string dir = MakeTempDir("locomem-haproxy-check");
  auto check = ChildProcess::Start(
      ChildProcess::Options::Command(HaproxyPath(), {"-c", "-f", kShippedConfig}, dir + "/check.log"));
  ASSERT_NE(check, nullptr);
  const auto code = check->Wait(std::chrono::seconds(60));
  EXPECT_EQ(code, 0) << check->Log();
  EXPECT_NE(check->Log().find("Configuration file is valid"), std::string::npos) << check->Log();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

// haproxy's view of one server: the status column of the stats CSV ("UP", "DOWN", ...).
std::map<std::string, std::string> ServerStates(int stats_port) {
  httplib::Client c("127.0.0.1", stats_port);
  c.set_connection_timeout(std::chrono::seconds(2));
  c.set_read_timeout(std::chrono::seconds(5));
  c.set_url_encode(false);  // ";csv" as it is, not %3B
  std::map<std::string, std::string> out;
  auto res = c.Get("/stats;csv");
  if (!res || res->status != 200) return out;
  std::istringstream lines(res->body);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> cols;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) cols.push_back(f);
    // pxname,svname,...: column 17 is status.
    if (cols.size() > 17 && cols[0].rfind("prediction_", 0) == 0 && cols[1].rfind("pred", 0) == 0)
      out[cols[0] + "/" + cols[1]] = cols[17];
  }
  return out;
}

// Sum of locomem_predictions_total over its labels, read from a replica's /metrics.
double Predictions(const Service& replica) {
  auto http = replica.Http({});
  auto res = http->Get("/metrics");
  if (!res || res->status != 200) return -1;
  double sum = 0;
  std::istringstream lines(res->body);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("locomem_predictions_total{", 0) == 0) sum += std::stod(line.substr(line.rfind(' ') + 1));
  return sum;
}

class LoadBalancer : public ::testing::Test {
 protected:
  /// How replica 1 is started (replica 2 always with the defaults).
  virtual Launch FirstReplica() const { return Launch{}; }

  void SetUp() override {
    REQUIRE_HAPROXY();
    r1_ = StartPredictionService(FirstReplica());
    ASSERT_TRUE(r1_);
    r2_ = StartPredictionService(Launch{});
    ASSERT_TRUE(r2_);
    dir_ = MakeTempDir("locomem-haproxy");
    for (int attempt = 0; attempt < 4 && !haproxy_; ++attempt) {
      grpc_port_ = PickFreePort();
      http_port_ = PickFreePort();
      stats_port_ = PickFreePort();
      ChildProcess::Options o =
          ChildProcess::Options::Command(HaproxyPath(), {"-db", "-f", kShippedConfig}, dir_ + "/haproxy.log");
      o.env = {{"LOCOMEM_LB_GRPC_BIND", LoopbackAddress(grpc_port_)},
               {"LOCOMEM_LB_HTTP_BIND", LoopbackAddress(http_port_)},
               {"LOCOMEM_LB_STATS_BIND", LoopbackAddress(stats_port_)},
               {"LOCOMEM_PRED1_HOST", "127.0.0.1"},
               {"LOCOMEM_PRED2_HOST", "127.0.0.1"},
               {"LOCOMEM_PRED1_GRPC_PORT", std::to_string(r1_->grpc_port)},
               {"LOCOMEM_PRED1_HTTP_PORT", std::to_string(r1_->http_port)},
               {"LOCOMEM_PRED2_GRPC_PORT", std::to_string(r2_->grpc_port)},
               {"LOCOMEM_PRED2_HTTP_PORT", std::to_string(r2_->http_port)}};
      std::string error;
      haproxy_ = ChildProcess::Start(o, &error);
      ASSERT_NE(haproxy_, nullptr) << error;
      if (WaitUntil([&] { return !haproxy_->Running() || AllServers("UP"); }, std::chrono::seconds(30)) &&
          haproxy_->Running())
        break;
      const bool port_race = haproxy_->Log().find("cannot bind") != std::string::npos;
      std::string states;
      for (const auto& [server, state] : ServerStates(stats_port_)) states += " " + server + "=" + state;
      ASSERT_TRUE(port_race) << "haproxy did not see both replicas UP (" << states << "):\n"
                             << haproxy_->Log();
      haproxy_.reset();
    }
    ASSERT_NE(haproxy_, nullptr) << "no free ports for haproxy";
    grpc::ChannelArguments args;
    args.SetMaxSendMessageSize(64 << 20);
    args.SetMaxReceiveMessageSize(64 << 20);
    stub_ = v1::PredictionService::NewStub(
        grpc::CreateCustomChannel(LoopbackAddress(grpc_port_), grpc::InsecureChannelCredentials(), args));
  }

  void TearDown() override {
    if (haproxy_ && haproxy_->Running()) haproxy_->Terminate(std::chrono::seconds(10));
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  bool AllServers(const std::string& state, const std::string& name = "") const {
    const auto states = ServerStates(stats_port_);
    int matching = 0;
    for (const auto& [server, s] : states)
      if (name.empty() || (server.size() > name.size() && server.substr(server.size() - name.size()) == name))
        matching += s == state ? 1 : -100;
    return matching == (name.empty() ? 4 : 2);
  }

  grpc::Status GrpcPredict(const std::string& session) {
    auto ctx = CallContext("");
    v1::PredictResult r;
    return stub_->Predict(ctx.get(), PredictRequestFor(session, ++ts_, Mode::kLevelGround), &r);
  }
  int RestPredict(const std::string& session) {
    httplib::Client c("127.0.0.1", http_port_);
    c.set_read_timeout(std::chrono::seconds(30));
    auto res = c.Post("/v1/predict", PredictJsonFor(session, ++ts_, Mode::kLevelGround), "application/json");
    return res ? res->status : -1;
  }

  std::unique_ptr<Service> r1_;
  std::unique_ptr<Service> r2_;
  std::string dir_;
  std::unique_ptr<ChildProcess> haproxy_;
  std::unique_ptr<v1::PredictionService::Stub> stub_;
  int grpc_port_ = 0;
  int http_port_ = 0;
  int stats_port_ = 0;
  double ts_ = 0;
};

TEST_F(LoadBalancer, GrpcAndRestReachBothReplicasAndTheSurvivorTakesAllAfterKill9) {
  // gRPC: one client channel, calls balanced one by one over HTTP/2.
  for (int i = 0; i < 6; ++i) {
    const grpc::Status s = GrpcPredict("lb-grpc");
    ASSERT_TRUE(s.ok()) << s.error_message() << "\n" << haproxy_->Log();
  }
  const double g1 = Predictions(*r1_);
  const double g2 = Predictions(*r2_);
  EXPECT_GT(g1, 0) << "no gRPC call reached replica 1";
  EXPECT_GT(g2, 0) << "no gRPC call reached replica 2";
  EXPECT_EQ(g1 + g2, 6);
  // REST.
  for (int i = 0; i < 6; ++i) ASSERT_EQ(RestPredict("lb-rest"), 200) << haproxy_->Log();
  EXPECT_GT(Predictions(*r1_), g1) << "no REST call reached replica 1";
  EXPECT_GT(Predictions(*r2_), g2) << "no REST call reached replica 2";
  EXPECT_EQ(Predictions(*r1_) + Predictions(*r2_), 12);

  r1_->process->Kill();  // SIGKILL
  // Bounded wait for the health checks (1 s apart, 2 failures) to mark it DOWN.
  ASSERT_TRUE(WaitUntil([&] { return AllServers("DOWN", "/pred1"); }, std::chrono::seconds(30)))
      << haproxy_->Log();
  EXPECT_TRUE(AllServers("UP", "/pred2"));
  const double before = Predictions(*r2_);
  for (int i = 0; i < 5; ++i) {
    const grpc::Status s = GrpcPredict("lb-after");
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(RestPredict("lb-after"), 200);
  }
  EXPECT_EQ(Predictions(*r2_), before + 10);
  EXPECT_TRUE(haproxy_->Running()) << haproxy_->Log();
}

// Replica 1 queues what it cannot start within 20 ms (overload_action
// queue): a backlog makes it overloaded, /readyz 503, without shedding.
class OverloadedReplica : public LoadBalancer {
 protected:
  Launch FirstReplica() const override {
    Launch l;
    l.server_yaml = "decision_budget_ms: 20\noverload_action: queue\nmax_pending: 4096";
    return l;
  }
};

TEST_F(OverloadedReplica, IsTakenOutWhileOverloadedAndComesBackAfter) {
  // Callers straight to replica 1 (not through haproxy), many at once, until
  // haproxy has taken it out: its events wait past their decision budget.
  std::atomic<bool> stop{false};
  std::vector<std::thread> callers;
  for (int t = 0; t < 48; ++t) {
    callers.emplace_back([&, t] {
      auto stub = v1::PredictionService::NewStub(r1_->Channel({}));
      const auto request = PredictRequestFor("load-" + std::to_string(t), 1.0, Mode::kLevelGround);
      for (double ts = 1.0; !stop.load(); ts += 1.0) {
        auto req = request;
        req.set_timestamp(ts);
        auto ctx = CallContext("");
        v1::PredictResult r;
        (void)stub->Predict(ctx.get(), req, &r);
      }
    });
  }
  const bool out = WaitUntil([&] { return AllServers("DOWN", "/pred1"); }, std::chrono::seconds(60));
  // Meanwhile haproxy's callers are answered by replica 2.
  const grpc::Status during = GrpcPredict("lb-during");
  const int rest_during = RestPredict("lb-during");
  stop.store(true);
  for (auto& c : callers) c.join();
  ASSERT_TRUE(out) << "haproxy never took the overloaded replica out\n" << r1_->Log();
  EXPECT_TRUE(during.ok()) << during.error_message();
  EXPECT_EQ(rest_during, 200);
  EXPECT_NE(r1_->Log().find("overloaded"), std::string::npos) << r1_->Log();
  // Out for its answer (/readyz 503 "overloaded"), not for a dead process.
  EXPECT_NE(haproxy_->Log().find("pred1 is DOWN, reason: Layer7 wrong status, code: 503"), std::string::npos)
      << haproxy_->Log();
  // The backlog gone, /readyz is 200 again: back in rotation (rise 2).
  EXPECT_TRUE(WaitUntil([&] { return AllServers("UP"); }, std::chrono::seconds(60))) << haproxy_->Log();
  EXPECT_TRUE(r1_->process->Running());
}

}  // namespace
}  // namespace locomem::testing
