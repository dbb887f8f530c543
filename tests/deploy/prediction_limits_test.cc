// Rate limits of the REAL locomem-prediction binary, gRPC and REST: the
// per-session and the per-client buckets refuse with RESOURCE_EXHAUSTED /
// 429 and a retry-after (trailing metadata / Retry-After header), other
// sessions and clients are unaffected, and calls are admitted again once the
// bucket refilled. Rates are slow (one token per 5 s) so that a loaded
// machine cannot refill a bucket between the calls that must exhaust it.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "cert_fixture.h"
#include "service_launch.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

struct Outcome {
  grpc::Status status;
  std::string retry_after;  // trailing metadata
};

class PredictionLimits : public ::testing::Test {
 protected:
  void StartWith(const std::string& rate_yaml) {
    const std::string dir = MakeTempDir("locomem-limits");
    Launch l;
    l.config_yaml = "security:\n  tokens_file: " + WriteTokenFile(dir) + "\n  rate_limit:\n" + rate_yaml;
    server_ = StartPredictionService(l);
    ASSERT_TRUE(server_);
    stub_ = v1::PredictionService::NewStub(server_->Channel({}));
  }
  Outcome Predict(const std::string& token, const std::string& session) {
    auto ctx = CallContext(token);
    v1::PredictResult out;
    Outcome o;
    o.status = stub_->Predict(ctx.get(), PredictRequestFor(session, ++ts_, Mode::kLevelGround), &out);
    const auto& md = ctx->GetServerTrailingMetadata();
    if (auto it = md.find("retry-after"); it != md.end())
      o.retry_after.assign(it->second.data(), it->second.size());
    return o;
  }
  httplib::Result Rest(const std::string& token, const std::string& session) {
    auto client = server_->Http({});
    return client->Post("/v1/predict", Bearer(token), PredictJsonFor(session, ++ts_, Mode::kLevelGround),
                        "application/json");
  }
  /// Retries (sleeping the advertised retry-after) until admitted; false after 60 s.
  bool RecoversGrpc(const std::string& token, const std::string& session) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < until) {
      const Outcome o = Predict(token, session);
      if (o.status.ok()) return true;
      if (o.status.error_code() != StatusCode::RESOURCE_EXHAUSTED) {
        ADD_FAILURE() << o.status.error_message();
        return false;
      }
      std::this_thread::sleep_for(std::chrono::seconds(std::max(1, std::atoi(o.retry_after.c_str()))));
    }
    return false;
  }
  bool RecoversRest(const std::string& token, const std::string& session) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < until) {
      auto r = Rest(token, session);
      if (!r) return false;
      if (r->status == 200) return true;
      if (r->status != 429) {
        ADD_FAILURE() << r->status << " " << r->body;
        return false;
      }
      std::this_thread::sleep_for(
          std::chrono::seconds(std::max(1, std::atoi(r->get_header_value("Retry-After").c_str()))));
    }
    return false;
  }
  void TearDown() override {
    if (server_) {
      EXPECT_EQ(server_->process->Terminate(), 0) << server_->Log();
    }
  }

  std::unique_ptr<Service> server_;
  std::unique_ptr<v1::PredictionService::Stub> stub_;
  double ts_ = 9000;
};

TEST_F(PredictionLimits, PerSessionLimitRefusesWithRetryAfterAndRecovers) {
  ASSERT_NO_FATAL_FAILURE(StartWith("    session: {rate_per_second: 0.2, burst: 2}\n"));
  // gRPC: the burst, then RESOURCE_EXHAUSTED with retry-after; another session is unaffected.
  ASSERT_TRUE(Predict(kGatewayToken, "w1").status.ok());
  ASSERT_TRUE(Predict(kGatewayToken, "w1").status.ok());
  const Outcome refused = Predict(kGatewayToken, "w1");
  EXPECT_EQ(refused.status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.status.error_message().find("session 'w1'"), std::string::npos)
      << refused.status.error_message();
  EXPECT_GE(std::atoi(refused.retry_after.c_str()), 1) << "retry-after '" << refused.retry_after << "'";
  EXPECT_TRUE(Predict(kGatewayToken, "w2").status.ok());
  EXPECT_TRUE(Predict(kAdminToken, "w2").status.ok()) << "second call of w2 is within its burst";

  // REST: same limits, 429 with Retry-After and the JSON error.
  ASSERT_EQ(Rest(kGatewayToken, "w3")->status, 200);
  ASSERT_EQ(Rest(kGatewayToken, "w3")->status, 200);
  auto r = Rest(kGatewayToken, "w3");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_GE(std::atoi(r->get_header_value("Retry-After").c_str()), 1) << r->get_header_value("Retry-After");
  EXPECT_NE(r->body.find("\"status\":\"RESOURCE_EXHAUSTED\""), std::string::npos) << r->body;
  // The session bucket is shared by both transports.
  EXPECT_EQ(Predict(kGatewayToken, "w3").status.error_code(), StatusCode::RESOURCE_EXHAUSTED);

  EXPECT_TRUE(RecoversGrpc(kGatewayToken, "w1"));
  EXPECT_TRUE(RecoversRest(kGatewayToken, "w3"));
}

TEST_F(PredictionLimits, PerClientLimitRefusesThatClientOnlyAndRecovers) {
  ASSERT_NO_FATAL_FAILURE(StartWith("    client: {rate_per_second: 0.2, burst: 3}\n"));
  ASSERT_TRUE(Predict(kGatewayToken, "a1").status.ok());
  ASSERT_TRUE(Predict(kGatewayToken, "a2").status.ok());
  ASSERT_EQ(Rest(kGatewayToken, "a3")->status, 200);
  // The client's fourth call, in any session and on any transport, is refused.
  const Outcome refused = Predict(kGatewayToken, "a4");
  EXPECT_EQ(refused.status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.status.error_message().find("client 'gw-a'"), std::string::npos)
      << refused.status.error_message();
  EXPECT_GE(std::atoi(refused.retry_after.c_str()), 1);
  auto r = Rest(kGatewayToken, "a5");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_GE(std::atoi(r->get_header_value("Retry-After").c_str()), 1);
  // Other clients have their own buckets.
  EXPECT_TRUE(Predict(kAdminToken, "a4").status.ok());
  EXPECT_EQ(Rest(kSiteBToken, "site-b-1")->status, 200);

  EXPECT_TRUE(RecoversGrpc(kGatewayToken, "a6"));
  EXPECT_TRUE(RecoversRest(kGatewayToken, "a7"));
}

}  // namespace
}  // namespace locomem::testing
