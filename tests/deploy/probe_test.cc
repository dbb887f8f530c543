// locomem-probe (the real binary) against real servers: the test's gRPC and
// HTTP servers (plaintext, TLS, mTLS) and, when they are built, the real
// locomem-memory and locomem-prediction binaries.
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "cert_fixture.h"
#include "support/ports.h"
#include "support/process.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

struct ProbeRun {
  int exit_code = -1;
  std::string output;
};

ProbeRun RunProbe(const std::vector<std::string>& args) {
  static const std::string dir = MakeTempDir("locomem-probe-test");
  static int n = 0;
  ChildProcess::Options o;
  o.path = BinaryPath("services/probe/locomem-probe");
  o.args = args;
  o.log_file = dir + "/probe-" + std::to_string(++n) + ".log";
  std::string error;
  auto child = ChildProcess::Start(o, &error);
  if (!child) return {-1, error};
  auto code = child->Wait(60s);
  return {code.value_or(-2), child->Log()};
}

class Probe : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Certs().error.empty()) << Certs().error;
    ASSERT_TRUE(Exists(BinaryPath("services/probe/locomem-probe"))) << "locomem-probe not built";
  }
};

TEST_F(Probe, GrpcPlaintextServingNotServingAndUnreachable) {
  auto server = TestGrpcServer::Start({}, TestTokens());
  ASSERT_TRUE(server);
  auto ok = RunProbe({"--addr", server->address(), "--timeout", "20"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("SERVING"), std::string::npos) << ok.output;
  server->server->GetHealthCheckService()->SetServingStatus(false);
  auto down = RunProbe({"--addr", server->address(), "--timeout", "20"});
  EXPECT_EQ(down.exit_code, 1) << down.output;
  EXPECT_NE(down.output.find("NOT_SERVING"), std::string::npos) << down.output;
  auto unknown = RunProbe({"--addr", server->address(), "--service", "no.such.Service", "--timeout", "20"});
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  auto gone = RunProbe({"--addr", LoopbackAddress(PickFreePort()), "--timeout", "1"});
  EXPECT_EQ(gone.exit_code, 1) << gone.output;
  EXPECT_EQ(RunProbe({}).exit_code, 1) << "usage error";
  EXPECT_EQ(RunProbe({"--help"}).exit_code, 0);
}

TEST_F(Probe, GrpcMutualTls) {
  const auto& c = Certs();
  security::SecurityConfig cfg;
  cfg.tls = {c.server_crt, c.server_key, c.ca_crt, true};
  auto server = TestGrpcServer::Start(cfg, {});
  ASSERT_TRUE(server);
  auto ok = RunProbe({"--addr", server->address(), "--tls", "--ca", c.ca_crt, "--cert", c.client_crt, "--key",
                      c.client_key, "--server-name", "localhost", "--timeout", "20"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  auto no_cert = RunProbe({"--addr", server->address(), "--tls", "--ca", c.ca_crt, "--server-name",
                           "localhost", "--timeout", "5"});
  EXPECT_EQ(no_cert.exit_code, 1) << no_cert.output;
  auto plain = RunProbe({"--addr", server->address(), "--timeout", "5"});
  EXPECT_EQ(plain.exit_code, 1) << plain.output;
}

TEST_F(Probe, HttpAndHttps) {
  auto plain = TestHttpServer::Start({}, {});
  ASSERT_TRUE(plain);
  const std::string base = "http://127.0.0.1:" + std::to_string(plain->port);
  EXPECT_EQ(RunProbe({"--http", base + "/healthz", "--timeout", "20"}).exit_code, 0);
  auto missing = RunProbe({"--http", base + "/readyz", "--timeout", "20"});
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("HTTP 404"), std::string::npos) << missing.output;

  const auto& c = Certs();
  security::SecurityConfig cfg;
  cfg.tls = {c.server_crt, c.server_key, "", false};
  auto tls = TestHttpServer::Start(cfg, {});
  ASSERT_TRUE(tls);
  const std::string url = "https://localhost:" + std::to_string(tls->port) + "/healthz";
  auto ok = RunProbe({"--http", url, "--ca", c.ca_crt, "--timeout", "20"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(RunProbe({"--http", url, "--timeout", "5"}).exit_code, 1) << "https without --ca";
}

// The real services: skipped until their binaries exist in this build.
TEST_F(Probe, RealMemoryService) {
  const std::string bin = BinaryPath("services/memory/locomem-memory");
  if (!Exists(bin)) GTEST_FAIL() << "locomem-memory is not built (" << bin << ")";
  const std::string dir = MakeTempDir("locomem-probe-memory");
  const int port = PickFreePort();
  ChildProcess::Options o;
  o.path = bin;
  o.args = {"--listen", LoopbackAddress(port), "--db", dir + "/ltm.db"};
  o.log_file = dir + "/memory.log";
  auto child = ChildProcess::Start(o);
  ASSERT_TRUE(child);
  bool serving = WaitUntil(
      [&] {
        return RunProbe({"--addr", LoopbackAddress(port), "--timeout", "2"}).exit_code == 0;
      },
      90s);
  EXPECT_TRUE(serving) << child->Log();
  child->Terminate();
  EXPECT_EQ(RunProbe({"--addr", LoopbackAddress(port), "--timeout", "2"}).exit_code, 1);
}

TEST_F(Probe, RealPredictionService) {
  const std::string bin = BinaryPath("services/prediction/locomem-prediction");
  if (!Exists(bin)) GTEST_FAIL() << "locomem-prediction is not built (" << bin << ")";
  const std::string dir = MakeTempDir("locomem-probe-prediction");
  const int port = PickFreePort();
  const int http_port = PickFreePort();
  ChildProcess::Options o;
  o.path = bin;
  o.args = {"--listen",      LoopbackAddress(port),
            "--http-listen", LoopbackAddress(http_port),
            "--memory",      "embedded",
            "--db",          dir + "/ltm.db",
            "--backend",     "local"};
  o.log_file = dir + "/prediction.log";
  auto child = ChildProcess::Start(o);
  ASSERT_TRUE(child);
  EXPECT_TRUE(WaitUntil(
      [&] {
        return RunProbe({"--addr", LoopbackAddress(port), "--timeout", "2"}).exit_code == 0;
      },
      90s))
      << child->Log();
  const std::string readyz = "http://127.0.0.1:" + std::to_string(http_port) + "/readyz";
  EXPECT_TRUE(WaitUntil(
      [&] {
        return RunProbe({"--http", readyz, "--timeout", "2"}).exit_code == 0;
      },
      60s))
      << child->Log();
}

}  // namespace
}  // namespace locomem::testing
