// REST end to end on a real cpp-httplib server: HTTPS and mutual TLS, bearer
// tokens per route (401/403 before the handler; nothing stored), session
// patterns, and 429 + Retry-After that recovers.
#include <gtest/gtest.h>

#include "cert_fixture.h"
#include "locomem/security/tls.h"
#include "support/process.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using security::SecurityConfig;
using security::TlsClientConfig;

std::unique_ptr<httplib::Client> Client(int port, bool tls, bool with_cert, bool rogue = false) {
  const auto& c = Certs();
  TlsClientConfig t;
  if (tls) {
    t.ca_file = c.ca_crt;
    if (with_cert) {
      t.cert_file = rogue ? c.rogue_crt : c.client_crt;
      t.key_file = rogue ? c.rogue_key : c.client_key;
    }
  }
  auto client = security::MakeHttpClient("127.0.0.1", port, t);
  EXPECT_TRUE(client.ok()) << client.status().ToString();
  (*client)->set_connection_timeout(std::chrono::seconds(20));
  (*client)->set_read_timeout(std::chrono::seconds(20));
  return std::move(*client);
}

httplib::Headers Bearer(const std::string& token) {
  if (token.empty()) return {};
  return {{"Authorization", "Bearer " + token}};
}

/// What a test keeps of an answer (status -1: no answer at all).
struct Reply {
  int status = -1;
  std::string body;
  httplib::Headers headers;
  [[nodiscard]] std::string header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? "" : it->second;
  }
};

int PostPredict(httplib::Client& c, const std::string& token, const std::string& session,
                Reply* keep = nullptr) {
  auto res = c.Post("/v1/predict", Bearer(token), "{\"session_id\":\"" + session + "\"}", "application/json");
  const int status = res ? res->status : -1;
  if (keep != nullptr && res) *keep = Reply{res->status, res->body, res->headers};
  return status;
}

int Get(httplib::Client& c, const std::string& path, const std::string& token) {
  auto res = c.Get(path, Bearer(token));
  return res ? res->status : -1;
}

int Delete(httplib::Client& c, const std::string& path, const std::string& token) {
  auto res = c.Delete(path, Bearer(token));
  return res ? res->status : -1;
}

class HttpSecurity : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(Certs().error.empty()) << Certs().error; }
};

TEST_F(HttpSecurity, MutualTlsRefusesClientsWithoutAValidCertificate) {
  const auto& c = Certs();
  SecurityConfig cfg;
  cfg.tls = {c.server_crt, c.server_key, c.ca_crt, true};
  auto server = TestHttpServer::Start(cfg, {});
  ASSERT_TRUE(server);
  EXPECT_EQ(Get(*Client(server->port, true, true), "/healthz", ""), 200);
  EXPECT_EQ(PostPredict(*Client(server->port, true, true), "", "w1"), 200);
  EXPECT_EQ(Get(*Client(server->port, true, false), "/healthz", ""), -1) << "no client certificate";
  EXPECT_EQ(Get(*Client(server->port, true, true, true), "/healthz", ""), -1)
      << "certificate from another CA";
  EXPECT_EQ(Get(*Client(server->port, false, false), "/healthz", ""), -1) << "plain HTTP to the HTTPS port";
  EXPECT_EQ(server->Stored(), std::vector<std::string>{"predict:w1"});
}

TEST_F(HttpSecurity, TlsWithoutClientCertificates) {
  const auto& c = Certs();
  SecurityConfig cfg;
  cfg.tls = {c.server_crt, c.server_key, "", false};
  auto server = TestHttpServer::Start(cfg, {});
  ASSERT_TRUE(server);
  EXPECT_EQ(Get(*Client(server->port, true, false), "/healthz", ""), 200);
  // A client that does not trust the server's CA refuses the server.
  auto untrusting = std::make_unique<httplib::Client>("https://127.0.0.1:" + std::to_string(server->port));
  untrusting->set_ca_cert_path(c.rogue_crt);
  untrusting->enable_server_certificate_verification(true);
  EXPECT_FALSE(untrusting->Get("/healthz"));
}

TEST_F(HttpSecurity, TokenRolesPerRouteAreCheckedBeforeTheHandler) {
  auto server = TestHttpServer::Start({}, TestTokens());
  ASSERT_TRUE(server);
  auto client = Client(server->port, false, false);
  Reply unauth;
  EXPECT_EQ(PostPredict(*client, "", "w1", &unauth), 401);
  EXPECT_EQ(unauth.header("WWW-Authenticate").rfind("Bearer", 0), 0u);
  EXPECT_NE(unauth.body.find("\"status\":\"UNAUTHENTICATED\""), std::string::npos) << unauth.body;
  EXPECT_EQ(PostPredict(*client, "wrong-token-0123456789", "w1"), 401);
  EXPECT_EQ(Get(*client, "/v1/sessions/w1", ""), 401);
  EXPECT_EQ(Get(*client, "/metrics", ""), 401);
  EXPECT_EQ(server->handler_calls.load(), 0) << "refusals happen before any handler logic";

  EXPECT_EQ(PostPredict(*client, kGatewayToken, "w1"), 200);
  EXPECT_EQ(Get(*client, "/v1/sessions/w1", kGatewayToken), 403);
  EXPECT_EQ(Delete(*client, "/v1/sessions/w1", kGatewayToken), 403);
  EXPECT_EQ(Get(*client, "/metrics", kGatewayToken), 403);
  EXPECT_EQ(Get(*client, "/healthz", ""), 200) << "health is public";
  EXPECT_EQ(server->handler_calls.load(), 1);

  EXPECT_EQ(PostPredict(*client, kAdminToken, "w2"), 200);
  EXPECT_EQ(Get(*client, "/v1/sessions/w1", kAdminToken), 200);
  EXPECT_EQ(Delete(*client, "/v1/sessions/w1", kAdminToken), 200);
  EXPECT_EQ(Get(*client, "/metrics", kAdminToken), 200);
  EXPECT_EQ(server->Stored(), (std::vector<std::string>{"predict:w1", "predict:w2", "delete:w1"}));
}

TEST_F(HttpSecurity, TheHandlerGetsTheCallerAdmittedFromTheHeaders) {
  auto server = TestHttpServer::Start({}, TestTokens());
  ASSERT_TRUE(server);
  auto client = Client(server->port, false, false);
  EXPECT_EQ(PostPredict(*client, kAdminToken, "w1"), 200);
  EXPECT_EQ(PostPredict(*client, kGatewayToken, "w2"), 200);
  EXPECT_EQ(PostPredict(*client, "", "w3"), 401);
  EXPECT_EQ(server->Callers(), (std::vector<std::string>{"ops", "gw-a"}));
  // Without tokens every caller is the anonymous admin, admitted once as well.
  auto open = TestHttpServer::Start({}, {});
  ASSERT_TRUE(open);
  EXPECT_EQ(PostPredict(*Client(open->port, false, false), "", "w1"), 200);
  EXPECT_EQ(open->Callers(), std::vector<std::string>{"anonymous"});
}

TEST_F(HttpSecurity, GatewayOnlyUsesItsSessions) {
  auto server = TestHttpServer::Start({}, TestTokens());
  ASSERT_TRUE(server);
  auto client = Client(server->port, false, false);
  Reply res;
  EXPECT_EQ(PostPredict(*client, kSiteBToken, "site-a-1", &res), 403);
  EXPECT_NE(res.body.find("PERMISSION_DENIED"), std::string::npos);
  EXPECT_EQ(PostPredict(*client, kSiteBToken, "site-b-1"), 200);
  EXPECT_EQ(server->Stored(), std::vector<std::string>{"predict:site-b-1"});
}

TEST_F(HttpSecurity, RateLimitsAnswer429WithRetryAfterAndRecover) {
  SecurityConfig cfg;
  cfg.session_rate = {.rate_per_second = 0.2, .burst = 2};
  auto server = TestHttpServer::Start(cfg, {});
  ASSERT_TRUE(server);
  auto client = Client(server->port, false, false);
  EXPECT_EQ(PostPredict(*client, "", "w1"), 200);
  EXPECT_EQ(PostPredict(*client, "", "w1"), 200);
  Reply res;
  EXPECT_EQ(PostPredict(*client, "", "w1", &res), 429);
  ASSERT_FALSE(res.header("Retry-After").empty());
  EXPECT_GE(std::stoi(res.header("Retry-After")), 1);
  EXPECT_NE(res.body.find("RESOURCE_EXHAUSTED"), std::string::npos);
  EXPECT_EQ(PostPredict(*client, "", "w2"), 200);
  EXPECT_TRUE(WaitUntil([&] { return PostPredict(*client, "", "w1") == 200; }, std::chrono::seconds(30)));
  EXPECT_EQ(server->Stored().size(), 4u);
}

TEST_F(HttpSecurity, ClientRateLimitRefusesBeforeTheHandler) {
  SecurityConfig cfg;
  cfg.client_rate = {.rate_per_second = 0.2, .burst = 2};
  auto server = TestHttpServer::Start(cfg, TestTokens());
  ASSERT_TRUE(server);
  auto client = Client(server->port, false, false);
  EXPECT_EQ(PostPredict(*client, kGatewayToken, "a"), 200);
  EXPECT_EQ(PostPredict(*client, kGatewayToken, "b"), 200);
  Reply res;
  EXPECT_EQ(PostPredict(*client, kGatewayToken, "c", &res), 429);
  EXPECT_FALSE(res.header("Retry-After").empty());
  EXPECT_EQ(server->handler_calls.load(), 2);
  EXPECT_EQ(PostPredict(*client, kAdminToken, "c"), 200);
  EXPECT_TRUE(
      WaitUntil([&] { return PostPredict(*client, kGatewayToken, "c") == 200; }, std::chrono::seconds(30)));
}

}  // namespace
}  // namespace locomem::testing
