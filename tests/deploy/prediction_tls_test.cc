// TLS and mutual TLS end to end on the REAL locomem-prediction binary, gRPC
// and REST, with certificates made by openssl at test time (cert_fixture):
// plaintext clients and clients that do not trust the server are refused by a
// TLS server; under required mTLS a client without a certificate, or with one
// from another CA, is refused; the verified certificate identity (CN and SAN)
// reaches authorisation: `identities:` map a certificate to a role and its
// sessions, and a token bound to a certificate identity is refused without it.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "cert_fixture.h"
#include "service_launch.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;
constexpr char kBoundToken[] = "bound-token-0123456789abcdef";

/// gw-bound is valid only with the certificate whose SAN is gw-01.site-a;
/// the certificate CN gateway-01 alone (no token) is a gateway for "site-a-*".
std::string IdentityTokens(const std::string& dir) {
  return WriteTokenFile(dir, std::string("  - {name: gw-bound, role: gateway, token: ") + kBoundToken +
                                 ", client_identity: gw-01.site-a}\n"
                                 "identities:\n"
                                 "  - {identity: gateway-01, role: gateway, sessions: [\"site-a-*\"]}\n");
}

security::TlsClientConfig RogueCertTls() {
  security::TlsClientConfig t = TestClientTls();
  t.cert_file = Certs().rogue_crt;
  t.key_file = Certs().rogue_key;
  return t;
}

security::TlsClientConfig WrongCaTls() {
  security::TlsClientConfig t = TestClientTls();
  t.ca_file = Certs().dir + "/rogue-ca.crt";
  return t;
}

class PredictionTls : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(Certs().error.empty()) << Certs().error; }

  /// Starts the binary with `tls_yaml` and the identity token file; health is polled with `probe`.
  void StartWith(const std::string& tls_yaml, const security::TlsClientConfig& probe) {
    const std::string dir = MakeTempDir("locomem-tls");
    Launch l;
    l.config_yaml = "security:\n  tokens_file: " + IdentityTokens(dir) + "\n" + tls_yaml;
    l.probe_tls = probe;
    server_ = StartPredictionService(l);
    ASSERT_TRUE(server_);
  }
  grpc::Status Predict(const security::TlsClientConfig& tls, const std::string& token,
                       const std::string& session) {
    auto stub = v1::PredictionService::NewStub(server_->Channel(tls));
    auto ctx = CallContext(token);
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::PredictResult out;
    return stub->Predict(ctx.get(), PredictRequestFor(session, ++ts_, Mode::kLevelGround), &out);
  }
  StatusCode GetSession(const security::TlsClientConfig& tls, const std::string& token,
                        const std::string& session) {
    auto stub = v1::PredictionService::NewStub(server_->Channel(tls));
    auto ctx = CallContext(token);
    v1::GetSessionRequest req;
    req.set_session_id(session);
    v1::GetSessionResponse out;
    return stub->GetSession(ctx.get(), req, &out).error_code();
  }
  /// HTTP status of POST /v1/predict, or -1 when no HTTP answer came (refused handshake).
  int RestPredict(const security::TlsClientConfig& tls, const std::string& token,
                  const std::string& session) {
    auto client = server_->Http(tls);
    if (!client) return -2;
    auto r = client->Post("/v1/predict", Bearer(token), PredictJsonFor(session, ++ts_, Mode::kLevelGround),
                          "application/json");
    return r ? r->status : -1;
  }
  int RestGet(const security::TlsClientConfig& tls, const std::string& token, const std::string& path) {
    auto client = server_->Http(tls);
    if (!client) return -2;
    auto r = client->Get(path, Bearer(token));
    return r ? r->status : -1;
  }
  void TearDown() override {
    if (server_) {
      EXPECT_EQ(server_->process->Terminate(), 0) << server_->Log();
    }
  }

  std::unique_ptr<Service> server_;
  double ts_ = 5000;
};

TEST_F(PredictionTls, TlsServerRefusesPlaintextAndUntrustingClients) {
  ASSERT_NO_FATAL_FAILURE(StartWith(ServerTlsYaml(), TestClientTls()));
  // gRPC: a plaintext client (even with a valid token) gets no answer; nor does a client trusting another CA.
  EXPECT_EQ(Predict({}, kGatewayToken, "site-a-1").error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(Predict(WrongCaTls(), kGatewayToken, "site-a-1").error_code(), StatusCode::UNAVAILABLE);
  const grpc::Status ok = Predict(TestClientTls(), kGatewayToken, "site-a-1");
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_EQ(Predict(TestClientTls(), "", "site-a-1").error_code(), StatusCode::UNAUTHENTICATED);
  // REST on the same certificate: plain HTTP to the HTTPS port gets no HTTP answer.
  EXPECT_LT(RestPredict({}, kGatewayToken, "site-a-1"), 0);
  EXPECT_LT(RestPredict(WrongCaTls(), kGatewayToken, "site-a-1"), 0);
  EXPECT_EQ(RestPredict(TestClientTls(), kGatewayToken, "site-a-1"), 200);
  EXPECT_EQ(RestPredict(TestClientTls(), "", "site-a-1"), 401);
  EXPECT_EQ(RestGet(TestClientTls(), "", "/healthz"), 200);
}

TEST_F(PredictionTls, RequiredClientCertificateRefusesClientsWithoutOneAndMapsItsIdentity) {
  ASSERT_NO_FATAL_FAILURE(
      StartWith(ServerTlsYaml(/*client_ca=*/true, /*require=*/true), TestClientTls(true)));
  const auto with_cert = TestClientTls(/*with_cert=*/true);
  // No client certificate, or one from another CA (same CN): the handshake fails, on both ports.
  EXPECT_EQ(Predict(TestClientTls(), kAdminToken, "site-a-1").error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(Predict(RogueCertTls(), kAdminToken, "site-a-1").error_code(), StatusCode::UNAVAILABLE);
  EXPECT_LT(RestPredict(TestClientTls(), kAdminToken, "site-a-1"), 0);
  EXPECT_LT(RestPredict(RogueCertTls(), kAdminToken, "site-a-1"), 0);
  EXPECT_LT(RestGet(TestClientTls(), "", "/healthz"), 0);

  // The certificate alone (CN gateway-01 in `identities:`): a gateway for site-a-* sessions.
  const grpc::Status ok = Predict(with_cert, "", "site-a-1");
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_EQ(Predict(with_cert, "", "site-b-1").error_code(), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(GetSession(with_cert, "", "site-a-1"), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(RestPredict(with_cert, "", "site-a-2"), 200);
  EXPECT_EQ(RestPredict(with_cert, "", "site-b-2"), 403);
  EXPECT_EQ(RestGet(with_cert, "", "/v1/sessions/site-a-1"), 403);
  // A token decides over the certificate's mapping: the admin may read the sessions.
  EXPECT_EQ(GetSession(with_cert, kAdminToken, "site-a-1"), StatusCode::OK);
  EXPECT_EQ(RestGet(with_cert, kAdminToken, "/v1/sessions/site-a-2"), 200);
  // A token bound to the certificate's SAN works with it.
  EXPECT_TRUE(Predict(with_cert, kBoundToken, "site-c-1").ok());
  EXPECT_EQ(RestPredict(with_cert, kBoundToken, "site-c-2"), 200);
}

TEST_F(PredictionTls, OptionalClientCertificateBindsTokensToTheCertificateIdentity) {
  ASSERT_NO_FATAL_FAILURE(StartWith(ServerTlsYaml(/*client_ca=*/true, /*require=*/false), TestClientTls()));
  const auto with_cert = TestClientTls(/*with_cert=*/true);
  // Without a certificate: ordinary tokens work, the bound one does not, and no identity applies.
  EXPECT_TRUE(Predict(TestClientTls(), kGatewayToken, "site-a-1").ok());
  EXPECT_EQ(Predict(TestClientTls(), kBoundToken, "site-a-1").error_code(), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Predict(TestClientTls(), "", "site-a-1").error_code(), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(RestPredict(TestClientTls(), kBoundToken, "site-a-1"), 401);
  EXPECT_EQ(RestPredict(TestClientTls(), "", "site-a-1"), 401);
  // With it: the bound token and the identity mapping apply; a certificate from another CA is refused.
  EXPECT_TRUE(Predict(with_cert, kBoundToken, "site-a-1").ok());
  EXPECT_TRUE(Predict(with_cert, "", "site-a-1").ok());
  EXPECT_EQ(RestPredict(with_cert, kBoundToken, "site-a-1"), 200);
  EXPECT_EQ(RestPredict(with_cert, "", "site-a-3"), 200);
  EXPECT_NE(Predict(RogueCertTls(), kBoundToken, "site-a-1").error_code(), StatusCode::OK);
  EXPECT_NE(RestPredict(RogueCertTls(), kBoundToken, "site-a-1"), 200);
}

}  // namespace
}  // namespace locomem::testing
