// The REAL locomem-memory binary with the security library wired in: TLS and
// API tokens from a config file (certificates made with openssl at test
// time), role checks before any handler touches the store, and the config
// loader's handling of partial and malformed sections (never an abort).
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cert_fixture.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "locomem/security/tls.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "support/ports.h"
#include "support/process.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// Token file for the binaries: gateway "gw-a" and admin "ops".
std::string WriteTokensFile(const std::string& dir) {
  const std::string path = dir + "/tokens.yaml";
  WriteFile(path, std::string("tokens:\n") +                                               //
                      "  - {name: gw-a, role: gateway, token: " + kGatewayToken + "}\n" +  //
                      "  - {name: ops, role: admin, token: " + kAdminToken + "}\n");
  return path;
}

security::TlsClientConfig ClientTls() {
  security::TlsClientConfig t;
  t.ca_file = Certs().ca_crt;
  t.server_name = "localhost";
  return t;
}

/// Polls the health service through `channel` (public: no token needed).
bool Serving(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  return stub->Check(&ctx, req, &resp).ok() &&
         resp.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

struct RunningMemory {
  std::unique_ptr<ChildProcess> process;
  std::string address;
  std::shared_ptr<grpc::Channel> channel;  // TLS when the server uses TLS
};

/// Starts locomem-memory with `config_text` (a YAML file) on a free port,
/// retrying on port collisions; empty `process` with ADD_FAILURE otherwise.
RunningMemory StartMemory(const std::string& dir, const std::string& config_text, bool tls) {
  RunningMemory m;
  const std::string config = dir + "/memory.yaml";
  // Short grace: the tests stop the server with nothing in flight.
  WriteFile(config, "shutdown_grace_seconds: 1\n" + config_text);
  for (int attempt = 0; attempt < 5; ++attempt) {
    m.address = LoopbackAddress(PickFreePort());
    ChildProcess::Options po;
    po.path = BinaryPath("services/memory/locomem-memory");
    po.args = {"--config", config, "--listen", m.address, "--db", dir + "/ltm.db"};
    po.log_file = dir + "/memory.log";
    std::string error;
    m.process = ChildProcess::Start(po, &error);
    if (!m.process) {
      ADD_FAILURE() << error;
      return m;
    }
    auto channel = tls ? security::MakeGrpcChannel(m.address, ClientTls())
                       : security::MakeGrpcChannel(m.address, security::TlsClientConfig{});
    if (!channel.ok()) {
      ADD_FAILURE() << channel.status().ToString();
      m.process.reset();
      return m;
    }
    m.channel = *channel;
    const bool up =
        WaitUntil([&] { return !m.process->Running() || Serving(m.channel); }, std::chrono::seconds(60));
    if (up && m.process->Running()) return m;
    const std::string log = m.process->Log();
    m.process.reset();
    if (log.find("cannot listen") == std::string::npos) {
      ADD_FAILURE() << "locomem-memory did not start:\n" << log;
      return m;
    }
  }
  ADD_FAILURE() << "no free port after 5 attempts";
  return m;
}

grpc::StatusCode ListSessions(const std::shared_ptr<grpc::Channel>& channel, const std::string& token,
                              v1::ListSessionsResponse* resp = nullptr) {
  auto stub = v1::MemoryService::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  if (!token.empty()) security::AddBearerToken(ctx, token);
  v1::ListSessionsRequest req;
  v1::ListSessionsResponse local;
  return stub->ListSessions(&ctx, req, resp ? resp : &local).error_code();
}

grpc::StatusCode AppendStm(const std::shared_ptr<grpc::Channel>& channel, const std::string& token,
                           const std::string& session) {
  auto stub = v1::MemoryService::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  if (!token.empty()) security::AddBearerToken(ctx, token);
  v1::AppendStmRequest req;
  req.set_session_id(session);
  auto* e = req.mutable_entry();
  e->set_timestamp(1.0);
  e->set_command("go up the stairs");
  e->set_mode(v1::STAIR_ASCENSION);
  e->set_environment("construction");
  e->set_primary_object("staircase");
  v1::AppendStmResponse resp;
  return stub->AppendStm(&ctx, req, &resp).error_code();
}

class MemoryServiceSecurity : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(Certs().error.empty()) << Certs().error; }
};

TEST_F(MemoryServiceSecurity, TlsAndTokensAdminOnlyAndRefusedCallsStoreNothing) {
  const std::string dir = MakeTempDir("locomem-memsec");
  const auto& c = Certs();
  RunningMemory m =
      StartMemory(dir,
                  "security:\n  tls: {cert_file: " + c.server_crt + ", key_file: " + c.server_key +
                      "}\n  tokens_file: " + WriteTokensFile(dir) + "\n",
                  /*tls=*/true);
  ASSERT_TRUE(m.process);

  EXPECT_EQ(ListSessions(m.channel, ""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ListSessions(m.channel, "not-a-valid-token-at-all"), grpc::StatusCode::UNAUTHENTICATED);
  // MemoryService is LTM/STM administration: admin only by default.
  EXPECT_EQ(AppendStm(m.channel, kGatewayToken, "site-a-w1"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(AppendStm(m.channel, "", "site-a-w1"), grpc::StatusCode::UNAUTHENTICATED);

  v1::ListSessionsResponse sessions;
  ASSERT_EQ(ListSessions(m.channel, kAdminToken, &sessions), grpc::StatusCode::OK);
  EXPECT_EQ(sessions.sessions_size(), 0) << "a refused AppendStm stored an entry";

  ASSERT_EQ(AppendStm(m.channel, kAdminToken, "site-a-w1"), grpc::StatusCode::OK);
  ASSERT_EQ(ListSessions(m.channel, kAdminToken, &sessions), grpc::StatusCode::OK);
  EXPECT_EQ(sessions.sessions_size(), 1);

  // The same port refuses plaintext clients.
  auto plain = security::MakeGrpcChannel(m.address, security::TlsClientConfig{});
  ASSERT_TRUE(plain.ok());
  EXPECT_NE(ListSessions(*plain, kAdminToken), grpc::StatusCode::OK);

  EXPECT_EQ(m.process->Terminate(), 0) << m.process->Log();
}

TEST_F(MemoryServiceSecurity, PlaintextTokensAreEnforcedByAdmit) {
  const std::string dir = MakeTempDir("locomem-memsec");
  RunningMemory m =
      StartMemory(dir, "security:\n  tokens_file: " + WriteTokensFile(dir) + "\n", /*tls=*/false);
  ASSERT_TRUE(m.process);
  EXPECT_EQ(AppendStm(m.channel, "", "w1"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(AppendStm(m.channel, kGatewayToken, "w1"), grpc::StatusCode::PERMISSION_DENIED);
  v1::ListSessionsResponse sessions;
  ASSERT_EQ(ListSessions(m.channel, kAdminToken, &sessions), grpc::StatusCode::OK);
  EXPECT_EQ(sessions.sessions_size(), 0);
  EXPECT_EQ(AppendStm(m.channel, kAdminToken, "w1"), grpc::StatusCode::OK);
  EXPECT_EQ(m.process->Terminate(), 0) << m.process->Log();
}

TEST_F(MemoryServiceSecurity, NoTokensMeansAccessControlDisabled) {
  const std::string dir = MakeTempDir("locomem-memsec");
  RunningMemory m = StartMemory(dir, "db: ignored-by-flag.db\n", /*tls=*/false);
  ASSERT_TRUE(m.process);
  EXPECT_EQ(AppendStm(m.channel, "", "w1"), grpc::StatusCode::OK);
  EXPECT_EQ(m.process->Terminate(), 0) << m.process->Log();
}

TEST(MemoryServiceConfigFile, PartialLtmSectionsKeepDefaults) {
  const std::string dir = MakeTempDir("locomem-memcfg");
  // Only some subsections and keys: the rest keep their defaults.
  RunningMemory m = StartMemory(dir,
                                "ltm:\n  index: exact\n  top_k: 7\n  decay: {rate_routine: 0.02}\n"
                                "stm: {retention_seconds: 600}\n",
                                /*tls=*/false);
  ASSERT_TRUE(m.process);
  EXPECT_EQ(AppendStm(m.channel, "", "w1"), grpc::StatusCode::OK);
  EXPECT_EQ(m.process->Terminate(), 0) << m.process->Log();
}

TEST(MemoryServiceConfigFile, MalformedConfigsExitWithCode2AndAMessage) {
  const std::string dir = MakeTempDir("locomem-memcfg");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ltm: [1, 2]\n", "ltm"},
      {"ltm:\n  weights: 0.5\n", "weights"},
      {"ltm:\n  penalty: {vagueness: high}\n", "vagueness"},
      {"ltm:\n  hnsw: {bogus: 1}\n", "bogus"},
      {"security:\n  tls: {cert_file: 3}\n  nonsense: 1\n", "security"},
      {"ltm: {index: exact\n", "invalid YAML"},
  };
  int n = 0;
  for (const auto& [text, expected] : cases) {
    const std::string config = dir + "/bad.yaml";
    WriteFile(config, text);
    ChildProcess::Options po;
    po.path = BinaryPath("services/memory/locomem-memory");
    po.args = {"--config", config, "--listen", "127.0.0.1:0", "--db", dir + "/ltm.db"};
    po.log_file = dir + "/bad-" + std::to_string(n++) + ".log";
    std::string error;
    auto p = ChildProcess::Start(po, &error);
    ASSERT_TRUE(p) << error;
    const auto code = p->Wait(std::chrono::seconds(60));
    ASSERT_TRUE(code.has_value()) << "still running with:\n" << text;
    EXPECT_EQ(*code, 2) << text << "\n" << p->Log();
    EXPECT_NE(p->Log().find("configuration error"), std::string::npos) << p->Log();
    EXPECT_NE(p->Log().find(expected), std::string::npos) << text << "\n" << p->Log();
  }
}

}  // namespace
}  // namespace locomem::testing
