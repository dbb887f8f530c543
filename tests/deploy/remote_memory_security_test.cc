// The prediction service's client of the memory service (RemoteMemory) with
// TLS, a client certificate (mTLS) and an API token, between the REAL
// binaries: with the right token predictions use the remote memory (not
// degraded, the session is in the memory service); with a wrong token they
// are answered degraded and the reason says UNAUTHENTICATED; a token in the
// config text is rejected (tokens come from a file or the environment).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "cert_fixture.h"
#include "service_launch.h"
#include "support/process.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

constexpr char kLinkToken[] = "prediction-link-token-0123456789";

class RemoteMemorySecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Certs().error.empty()) << Certs().error;
    dir_ = MakeTempDir("locomem-link");
    // Memory: TLS with required client certificates, admin token "prediction" for the link.
    Launch ml;
    ml.config_yaml = "security:\n  tokens_file: " +
                     WriteTokenFile(dir_, std::string("  - {name: prediction, role: admin, token: ") +
                                              kLinkToken + "}\n") +
                     "\n" + ServerTlsYaml(/*client_ca=*/true, /*require=*/true);
    ml.probe_tls = TestClientTls(/*with_cert=*/true);
    memory_ = StartMemoryService(ml);
    ASSERT_TRUE(memory_);
    WriteTextFile(dir_ + "/link.token", std::string(kLinkToken) + "\n");
  }

  /// memory.remote in the config file; the token from `token_env`.
  std::unique_ptr<Service> StartPrediction(const std::map<std::string, std::string>& token_env,
                                           const std::string& token_file_key = "") {
    Launch pl;
    pl.memory = memory_->grpc_address();
    pl.config_yaml = "memory:\n  remote:\n    tls:\n      ca_file: " + Certs().ca_crt +
                     "\n      cert_file: " + Certs().client_crt + "\n      key_file: " + Certs().client_key +
                     "\n      server_name: localhost\n" + token_file_key;
    pl.env = token_env;
    return StartPredictionService(pl);
  }

  v1::PredictResult Predict(Service& prediction, const std::string& session) {
    auto stub = v1::PredictionService::NewStub(prediction.Channel({}));
    auto ctx = CallContext("");
    v1::PredictResult out;
    const grpc::Status s =
        stub->Predict(ctx.get(), PredictRequestFor(session, ++ts_, Mode::kLevelGround), &out);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
  }

  int MemorySessions() {
    auto stub = v1::MemoryService::NewStub(memory_->Channel(TestClientTls(true)));
    auto ctx = CallContext(kAdminToken);
    v1::ListSessionsRequest req;
    v1::ListSessionsResponse resp;
    const grpc::Status s = stub->ListSessions(ctx.get(), req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.sessions_size();
  }

  std::string dir_;
  std::unique_ptr<Service> memory_;
  double ts_ = 100;
};

TEST_F(RemoteMemorySecurity, TlsClientCertificateAndTokenFromFileReachTheMemoryService) {
  auto prediction = StartPrediction({}, "    token_file: " + dir_ + "/link.token\n");
  ASSERT_TRUE(prediction);
  const v1::PredictResult r = Predict(*prediction, "site-a-w1");
  EXPECT_FALSE(r.degraded()) << r.fallback_reason();
  EXPECT_EQ(MemorySessions(), 1) << "the prediction's STM entry is in the memory service";
  const std::string log = prediction->Log();
  EXPECT_NE(log.find("TLS (CA "), std::string::npos) << log;
  EXPECT_NE(log.find("client certificate"), std::string::npos) << log;
  EXPECT_EQ(log.find(kLinkToken), std::string::npos) << "the link token was logged";
}

TEST_F(RemoteMemorySecurity, TokenFromTheEnvironmentWorksAndAWrongOneDegradesWithTheReason) {
  {
    auto prediction = StartPrediction({{"LOCOMEM_MEMORY_TOKEN_FILE", dir_ + "/link.token"}});
    ASSERT_TRUE(prediction);
    const v1::PredictResult r = Predict(*prediction, "site-a-w2");
    EXPECT_FALSE(r.degraded()) << r.fallback_reason();
  }
  EXPECT_EQ(MemorySessions(), 1);
  // LOCOMEM_MEMORY_TOKEN wins over the file named in the config.
  auto wrong = StartPrediction({{"LOCOMEM_MEMORY_TOKEN", "not-the-link-token-0123456789"}},
                               "    token_file: " + dir_ + "/link.token\n");
  ASSERT_TRUE(wrong);
  const v1::PredictResult r = Predict(*wrong, "site-a-w3");
  EXPECT_TRUE(r.degraded());
  EXPECT_NE(r.fallback_reason().find("UNAUTHENTICATED"), std::string::npos) << r.fallback_reason();
  EXPECT_EQ(MemorySessions(), 1) << "nothing was stored with the wrong token";
  EXPECT_NE(wrong->Log().find("refused this service's credentials"), std::string::npos) << wrong->Log();
}

TEST_F(RemoteMemorySecurity, TokensAreNotAcceptedInTheConfigText) {
  const std::string config = dir_ + "/bad.yaml";
  WriteTextFile(config, std::string("memory:\n  remote:\n    token: ") + kLinkToken + "\n");
  ChildProcess::Options o;
  o.path = BinaryPath("services/prediction/locomem-prediction");
  o.args = {"--config", config};
  o.log_file = dir_ + "/bad.log";
  auto child = ChildProcess::Start(o);
  ASSERT_TRUE(child);
  EXPECT_EQ(child->Wait(std::chrono::seconds(30)), 2);
  EXPECT_NE(child->Log().find("config: 'memory.remote.token' is a secret, not read from the configuration "
                              "file: set LOCOMEM_MEMORY_TOKEN or memory.remote.token_file instead at "),
            std::string::npos)
      << child->Log();
  EXPECT_EQ(child->Log().find(kLinkToken), std::string::npos);
}

// The `locomem memory` admin commands reach a secured memory service with the
// same TLS / mTLS and token settings as the prediction service's link:
// flags for the certificates, the token from a file or the environment.
TEST_F(RemoteMemorySecurity, CliMemoryCommandsSendTlsClientCertificateAndToken) {
  auto run = [&](const std::vector<std::string>& extra, const std::map<std::string, std::string>& env,
                 const std::string& log) {
    ChildProcess::Options o;
    o.path = BinaryPath("clients/cli/locomem");
    o.args = {"memory",
              "--target",
              memory_->grpc_address(),
              "--tls-ca",
              Certs().ca_crt,
              "--tls-cert",
              Certs().client_crt,
              "--tls-key",
              Certs().client_key,
              "--tls-server-name",
              "localhost"};
    o.args.insert(o.args.end(), extra.begin(), extra.end());
    o.args.emplace_back("stats");
    o.env = env;
    o.log_file = dir_ + "/" + log;
    std::string error;
    auto child = ChildProcess::Start(o, &error);
    EXPECT_TRUE(child) << error;
    if (!child) return std::make_pair(-1, std::string());
    const auto code = child->Wait(std::chrono::seconds(30));
    return std::make_pair(code.value_or(-1), child->Log());
  };
  const auto [no_token, no_token_log] = run({}, {}, "cli-none.log");
  EXPECT_NE(no_token, 0) << no_token_log;
  EXPECT_NE(no_token_log.find("UNAUTHENTICATED"), std::string::npos) << no_token_log;
  const auto [by_env, by_env_log] = run({}, {{"LOCOMEM_MEMORY_TOKEN", kLinkToken}}, "cli-env.log");
  EXPECT_EQ(by_env, 0) << by_env_log;
  const auto [by_file, by_file_log] = run({"--token-file", dir_ + "/link.token"}, {}, "cli-file.log");
  EXPECT_EQ(by_file, 0) << by_file_log;
  EXPECT_EQ(by_file_log.find(kLinkToken), std::string::npos);  // never printed
  // Without the client certificate the mTLS server refuses the connection.
  ChildProcess::Options o;
  o.path = BinaryPath("clients/cli/locomem");
  o.args = {"memory",    "--target",     memory_->grpc_address(),
            "--tls-ca",  Certs().ca_crt, "--tls-server-name",
            "localhost", "--timeout",    "3",
            "stats"};
  o.env = {{"LOCOMEM_MEMORY_TOKEN", kLinkToken}};
  o.log_file = dir_ + "/cli-nocert.log";
  auto child = ChildProcess::Start(o);
  ASSERT_TRUE(child);
  EXPECT_NE(child->Wait(std::chrono::seconds(30)).value_or(0), 0) << child->Log();
  // A certificate without its key is refused before any connection, naming the setting.
  o.args = {"memory",       "--target",   memory_->grpc_address(), "--tls-ca",
            Certs().ca_crt, "--tls-cert", Certs().client_crt,      "stats"};
  o.log_file = dir_ + "/cli-nokey.log";
  auto nokey = ChildProcess::Start(o);
  ASSERT_TRUE(nokey);
  EXPECT_NE(nokey->Wait(std::chrono::seconds(30)).value_or(0), 0);
  EXPECT_NE(nokey->Log().find("key"), std::string::npos) << nokey->Log();
}

}  // namespace
}  // namespace locomem::testing
