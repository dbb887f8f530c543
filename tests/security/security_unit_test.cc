// Unit tests of locomem_security's transport-independent parts: tokens,
// roles and access tables, token buckets (manual clock), secrets, config.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "cert_fixture.h"
#include "locomem/security/access_policy.h"
#include "locomem/security/capability.h"
#include "locomem/security/http_admission.h"
#include "locomem/security/rate_limiter.h"
#include "locomem/security/secrets.h"
#include "locomem/security/security_config.h"
#include "locomem/security/token_store.h"

namespace locomem::security {
namespace {

using namespace std::chrono_literals;

std::string WriteFile(const std::string& name, const std::string& text) {
  static const std::string dir = testing::MakeTempDir("locomem-sec-unit");
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(TokenStore, AuthenticatesByDigestPlainAndFileAndRejectsUnknown) {
  const std::string token_path = WriteFile("ops.token", "file-token-abcdefghijklmnop\n");
  const std::string path = WriteFile("tokens.yaml",
                                     "tokens:\n"
                                     "  - {name: gw, role: gateway, sha256: " +
                                         Sha256Hex("digest-token-abcdefghijkl") +
                                         "}\n"
                                         "  - {name: plain, role: admin, token: plain-token-abcdefghijklm}\n"
                                         "  - {name: ops, role: admin, token_file: " +
                                         token_path + "}\n");
  auto store = TokenStore::FromFile(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(store->token_count(), 3u);
  auto gw = store->Authenticate("digest-token-abcdefghijkl", {});
  ASSERT_TRUE(gw.ok());
  EXPECT_EQ(gw->name, "gw");
  EXPECT_EQ(gw->role, Role::kGateway);
  EXPECT_EQ(store->Authenticate("plain-token-abcdefghijklm", {})->role, Role::kAdmin);
  EXPECT_EQ(store->Authenticate("file-token-abcdefghijklmnop", {})->name, "ops");
  EXPECT_EQ(store->Authenticate("wrong-token-abcdefghijklm", {}).status().code(),
            StatusCode::kUnauthenticated);
  EXPECT_EQ(store->Authenticate("", {}).status().code(), StatusCode::kUnauthenticated);
}

TEST(TokenStore, RejectsBadFiles) {
  EXPECT_EQ(TokenStore::FromFile(WriteFile("a.yaml",
                                           "tokens:\n  - {name: x, role: admin, token: "
                                           "abcdefghijklmnopq, colour: red}\n"))
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(TokenStore::FromFile(WriteFile("b.yaml", "tokenz: []\n")).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(TokenStore::FromFile(
                WriteFile("c.yaml", "tokens:\n  - {name: x, role: boss, token: abcdefghijklmnopq}\n"))
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  // Too short, duplicate value, missing file.
  EXPECT_FALSE(
      TokenStore::FromFile(WriteFile("d.yaml", "tokens:\n  - {name: x, role: admin, token: short}\n")).ok());
  EXPECT_FALSE(
      TokenStore::FromFile(WriteFile("e.yaml",
                                     "tokens:\n  - {name: x, role: admin, token: abcdefghijklmnopq}\n"
                                     "  - {name: y, role: gateway, token: abcdefghijklmnopq}\n"))
          .ok());
  EXPECT_EQ(TokenStore::FromFile("/nonexistent/tokens.yaml").status().code(), StatusCode::kNotFound);
}

TEST(TokenStore, ErrorsNeverContainTheToken) {
  auto bad = TokenStore::FromFile(
      WriteFile("f.yaml", "tokens:\n  - {name: x, role: boss, token: s3cr3t-abcdefghijkl}\n"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message().find("s3cr3t"), std::string::npos) << bad.status().message();
}

TEST(TokenStore, EnvStringAndCertificateBinding) {
  auto store = TokenStore::FromEnvString("gw:gateway:env-token-abcdefghijk, ops:admin:env-admin-abcdefghijk");
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(store->Authenticate("env-admin-abcdefghijk", {})->role, Role::kAdmin);
  EXPECT_FALSE(TokenStore::FromEnvString("gw-gateway-token").ok());

  TokenStore bound;
  ASSERT_TRUE(bound.AddToken("gw1", Role::kGateway, "bound-token-abcdefghij", {}, "gateway-01").ok());
  ASSERT_TRUE(bound.AddIdentity("gateway-02", Role::kGateway, {{"site-b-*"}, {}}).ok());
  EXPECT_EQ(bound.Authenticate("bound-token-abcdefghij", {}).status().code(), StatusCode::kUnauthenticated);
  EXPECT_EQ(bound.Authenticate("bound-token-abcdefghij", {"gateway-01"})->client_identity, "gateway-01");
  auto by_cert = bound.Authenticate("", {"gateway-02", "gw-02.site-b"});
  ASSERT_TRUE(by_cert.ok());
  EXPECT_EQ(by_cert->name, "gateway-02");
  EXPECT_TRUE(by_cert->MaySession("site-b-7"));
  EXPECT_FALSE(by_cert->MaySession("site-a-7"));
  EXPECT_EQ(bound.Authenticate("", {"stranger"}).status().code(), StatusCode::kUnauthenticated);
}

TEST(BearerToken, ParsesSchemeCaseInsensitively) {
  EXPECT_EQ(BearerToken("Bearer abc"), "abc");
  EXPECT_EQ(BearerToken("bearer   abc  "), "abc");
  EXPECT_EQ(BearerToken("Basic abc"), "");
  EXPECT_EQ(BearerToken(""), "");
}

TEST(AccessPolicy, DefaultTablesAndOverrides) {
  const auto g = AccessPolicy::DefaultGrpc();
  EXPECT_EQ(g.Required("/grpc.health.v1.Health/Check"), Capability::kPublic);
  EXPECT_EQ(g.Required("/locomem.v1.PredictionService/Predict"), Capability::kPredict);
  EXPECT_EQ(g.Required("/locomem.v1.PredictionService/StreamPredict"), Capability::kPredict);
  EXPECT_EQ(g.Required("/locomem.v1.PredictionService/SubmitFeedback"), Capability::kPredict);
  EXPECT_EQ(g.Required("/locomem.v1.PredictionService/GetSession"), Capability::kAdminister);
  EXPECT_EQ(g.Required("/locomem.v1.DecisionService/GetDecision"), Capability::kReadOwnDecisions);
  EXPECT_EQ(g.Required("/locomem.v1.DecisionService/ListDecisions"), Capability::kReadOwnDecisions);
  EXPECT_EQ(g.Required("/locomem.v1.MemoryService/QueryLtm"), Capability::kAdminister);
  EXPECT_EQ(g.Required("/some.Unknown/Method"), Capability::kAdminister);
  const auto h = AccessPolicy::DefaultHttp();
  EXPECT_EQ(h.Required("GET /readyz"), Capability::kPublic);
  EXPECT_EQ(h.Required("POST /v1/predict"), Capability::kPredict);
  EXPECT_EQ(h.Required("GET /v1/decisions"), Capability::kReadOwnDecisions);
  EXPECT_EQ(h.Required("GET /v1/decisions/ev-1"), Capability::kReadOwnDecisions);
  EXPECT_EQ(h.Required("DELETE /v1/sessions/w1"), Capability::kAdminister);
  EXPECT_EQ(h.Required("GET /metrics"), Capability::kAdminister);

  // Role names keep the meaning they had for ordered roles; capability names work too.
  auto p = AccessPolicy::DefaultHttp();
  ASSERT_TRUE(p.Override({{"GET /metrics", "public"},
                          {"GET /v1/sessions/*", "gateway"},
                          {"GET /x", "auditor"},
                          {"GET /y", "read_own_decisions"}})
                  .ok());
  EXPECT_EQ(p.Required("GET /metrics"), Capability::kPublic);
  EXPECT_EQ(p.Required("GET /v1/sessions/w1"), Capability::kPredict);
  EXPECT_EQ(p.Required("GET /x"), Capability::kReadAllDecisions);
  EXPECT_EQ(p.Required("GET /y"), Capability::kReadOwnDecisions);
  EXPECT_FALSE(p.Override({{"GET /x", "root"}}).ok());

  Principal gw{"gw", Role::kGateway, "", {}, {}};
  EXPECT_TRUE(g.Check(gw, "/locomem.v1.PredictionService/Predict").ok());
  auto denied = g.Check(gw, "/locomem.v1.PredictionService/EndSession");
  EXPECT_EQ(denied.code(), StatusCode::kPermissionDenied);
  EXPECT_NE(denied.message().find("requires role admin"), std::string::npos) << denied.message();

  // An auditor reads decisions and nothing else.
  Principal auditor{"review", Role::kAuditor, "", {}, {}};
  EXPECT_TRUE(g.Check(auditor, "/locomem.v1.DecisionService/ListDecisions").ok());
  EXPECT_TRUE(h.Check(auditor, "GET /v1/decisions/ev-1").ok());
  for (const char* key :
       {"/locomem.v1.PredictionService/Predict", "/locomem.v1.PredictionService/StreamPredict",
        "/locomem.v1.PredictionService/SubmitFeedback", "/locomem.v1.PredictionService/EndSession",
        "/locomem.v1.MemoryService/DeleteLtmEvent",
        "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"}) {
    const Status s = g.Check(auditor, key);
    EXPECT_EQ(s.code(), StatusCode::kPermissionDenied) << key;
  }
  const Status predict = h.Check(auditor, "POST /v1/predict");
  EXPECT_EQ(predict.code(), StatusCode::kPermissionDenied);
  EXPECT_NE(predict.message().find("has role auditor; POST /v1/predict requires role gateway or admin"),
            std::string::npos)
      << predict.message();
  EXPECT_EQ(h.Check(auditor, "DELETE /v1/sessions/w1").code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(h.Check(auditor, "GET /metrics").code(), StatusCode::kPermissionDenied);
}

// The capability table of capability.h, row by row: any change to it must be deliberate.
TEST(Capability, TableOfEveryRole) {
  struct Row {
    Capability capability;
    bool public_, gateway, auditor, admin;
  };
  const Row rows[] = {
      {Capability::kPublic, true, true, true, true},
      {Capability::kPredict, false, true, false, true},
      {Capability::kReadOwnDecisions, false, true, true, true},
      {Capability::kReadAllDecisions, false, false, true, true},
      {Capability::kAdminister, false, false, false, true},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(std::string(CapabilityName(r.capability)));
    EXPECT_EQ(Allows(Role::kPublic, r.capability), r.public_);
    EXPECT_EQ(Allows(Role::kGateway, r.capability), r.gateway);
    EXPECT_EQ(Allows(Role::kAuditor, r.capability), r.auditor);
    EXPECT_EQ(Allows(Role::kAdmin, r.capability), r.admin);
  }
  EXPECT_EQ(RolesAllowed(Capability::kPredict), "gateway or admin");
  EXPECT_EQ(RolesAllowed(Capability::kReadAllDecisions), "auditor or admin");
  EXPECT_EQ(RolesAllowed(Capability::kAdminister), "admin");
}

// config/tokens.example.yaml loads, with one token of each role.
TEST(TokenStore, ShippedExampleFileLoads) {
  auto store = TokenStore::FromFile(std::string(LOCOMEM_SOURCE_DIR) + "/config/tokens.example.yaml");
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(store->Authenticate("example-gateway-token-change-me", {})->role, Role::kGateway);
  EXPECT_EQ(store->Authenticate("example-auditor-token-change-me", {})->role, Role::kAuditor);
  EXPECT_EQ(store->Authenticate("example-admin-token-change-me", {})->role, Role::kAdmin);
}

TEST(Capability, RoleAndRuleNames) {
  EXPECT_EQ(*ParseRole("auditor"), Role::kAuditor);
  EXPECT_EQ(*ParseRole(" Auditor "), Role::kAuditor);
  EXPECT_EQ(RoleName(Role::kAuditor), "auditor");
  EXPECT_EQ(ParseRole("root").status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(ParseRole("root").status().message().find("auditor"), std::string::npos);
  EXPECT_EQ(*ParseRuleCapability("admin"), Capability::kAdminister);
  EXPECT_EQ(*ParseRuleCapability("gateway"), Capability::kPredict);
  EXPECT_EQ(*ParseRuleCapability("public"), Capability::kPublic);
  EXPECT_EQ(*ParseRuleCapability("auditor"), Capability::kReadAllDecisions);
  EXPECT_EQ(*ParseRuleCapability("administer"), Capability::kAdminister);
  EXPECT_EQ(ParseRuleCapability("everything").status().code(), StatusCode::kInvalidArgument);
  // A token file and LOCOMEM_API_TOKENS accept the role.
  auto env = TokenStore::FromEnvString("review:auditor:auditor-token-abcdefghij");
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  EXPECT_EQ(env->Authenticate("auditor-token-abcdefghij", {})->role, Role::kAuditor);
  const std::string path = WriteFile("auditor.yaml",
                                     "tokens:\n  - {name: review, role: auditor, token: "
                                     "auditor-file-token-abcdefg}\n");
  auto file = TokenStore::FromFile(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(file->Authenticate("auditor-file-token-abcdefg", {})->role, Role::kAuditor);
}

struct ManualClock {
  std::chrono::steady_clock::time_point now{};
  RateLimiter::Clock fn() {
    return [this] { return now; };
  }
};

TEST(RateLimiter, TriggersAndRecovers) {
  ManualClock clock;
  RateLimiter limiter({.rate_per_second = 2, .burst = 3}, clock.fn());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Acquire("s1").allowed) << i;
  auto refused = limiter.Acquire("s1");
  EXPECT_FALSE(refused.allowed);
  EXPECT_DOUBLE_EQ(refused.retry_after_seconds, 0.5);
  EXPECT_TRUE(limiter.Acquire("s2").allowed) << "keys are independent";
  clock.now += 250ms;
  EXPECT_FALSE(limiter.Acquire("s1").allowed);
  clock.now += 250ms;
  EXPECT_TRUE(limiter.Acquire("s1").allowed) << "one token after 0.5 s at 2/s";
  clock.now += 10s;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Acquire("s1").allowed) << "refilled only up to burst";
  EXPECT_FALSE(limiter.Acquire("s1").allowed);
}

TEST(RateLimiter, DisabledAlwaysAllows) {
  RateLimiter limiter({});
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(limiter.Acquire("k").allowed);
  EXPECT_EQ(limiter.size(), 0u);
}

TEST(RateLimiter, MemoryIsBoundedAndIdleBucketsAreForgottenLosslessly) {
  ManualClock clock;
  RateLimiter limiter({.rate_per_second = 1, .burst = 2, .max_keys = 64, .shards = 4}, clock.fn());
  for (int i = 0; i < 10000; ++i) limiter.Acquire("key-" + std::to_string(i));
  EXPECT_LE(limiter.size(), 64u);
  // A drained bucket that was evicted only after refilling behaves like a new one.
  ASSERT_TRUE(limiter.Acquire("hot").allowed);
  ASSERT_TRUE(limiter.Acquire("hot").allowed);
  ASSERT_FALSE(limiter.Acquire("hot").allowed);
  clock.now += 3s;
  for (int i = 0; i < 1000; ++i) limiter.Acquire("other-" + std::to_string(i));
  EXPECT_TRUE(limiter.Acquire("hot").allowed);
  EXPECT_TRUE(limiter.Acquire("hot").allowed);
  EXPECT_FALSE(limiter.Acquire("hot").allowed);
}

TEST(Secrets, RedactsCredentialsInText) {
  const std::string text =
      "Authorization: Bearer abc.def-123 api_key=sk-live-1234567890abcdef "
      "{\"password\": \"hunter2\", \"mode\": \"walk\"} token: zzz-top";
  const std::string red = RedactSecrets(text);
  for (const char* secret : {"abc.def-123", "sk-live-1234567890abcdef", "hunter2", "zzz-top"}) {
    EXPECT_EQ(red.find(secret), std::string::npos) << secret << " in " << red;
  }
  EXPECT_NE(red.find("walk"), std::string::npos) << red;
  EXPECT_EQ(Fingerprint("x").rfind("<redacted sha256:", 0), 0u);
  EXPECT_EQ(Fingerprint("x").find('x', 1), std::string::npos);
}

TEST(Secrets, ResolvesFromEnvironmentOrFile) {
  using config::Environment;
  EXPECT_EQ(Environment().Secret("LOCOMEM_TEST_SECRET").status().code(), StatusCode::kNotFound);
  const std::string file = WriteFile("secret", "from-file\n");
  EXPECT_EQ(*Environment({{"LOCOMEM_TEST_SECRET_FILE", file}}).Secret("LOCOMEM_TEST_SECRET"), "from-file");
  EXPECT_EQ(*Environment({{"LOCOMEM_TEST_SECRET_FILE", file}, {"LOCOMEM_TEST_SECRET", "from-env"}})
                 .Secret("LOCOMEM_TEST_SECRET"),
            "from-env");
  EXPECT_FALSE(
      Environment({{"LOCOMEM_TEST_SECRET_FILE", "/nonexistent/secret"}}).Secret("LOCOMEM_TEST_SECRET").ok());
}

TEST(SecurityConfig, ParsesAndRejectsUnknownKeys) {
  auto cfg = ParseSecurityConfig(
      YAML::Load("tls: {cert_file: /c, key_file: /k, client_ca_file: /ca, require_client_cert: true}\n"
                 "tokens_file: /t.yaml\n"
                 "http_access: {'GET /metrics': public}\n"
                 "rate_limit: {client: {rate_per_second: 5, burst: 10}, session: {rate_per_second: 1}, "
                 "max_keys: 500}\n"));
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_EQ(cfg->tls.cert_file, "/c");
  EXPECT_TRUE(cfg->tls.require_client_cert);
  EXPECT_EQ(cfg->tokens_file, "/t.yaml");
  EXPECT_EQ(cfg->http_access.at("GET /metrics"), "public");
  EXPECT_DOUBLE_EQ(cfg->client_rate.burst, 10);
  EXPECT_EQ(cfg->session_rate.max_keys, 500u);
  EXPECT_EQ(ParseSecurityConfig(YAML::Load("tls: {certfile: /c}")).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSecurityConfig(YAML::Load("rate_limit: {client: {burst: 0}}")).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(ParseSecurityConfig(YAML::Node()).ok());

  using config::Environment;
  EXPECT_FALSE(ApplySecurityEnv(*cfg, Environment({{"LOCOMEM_TLS_REQUIRE_CLIENT_CERT", "maybe"}})).ok());
  EXPECT_TRUE(ApplySecurityEnv(*cfg, Environment({{"LOCOMEM_TLS_REQUIRE_CLIENT_CERT", "false"},
                                                  {"LOCOMEM_TLS_CERT_FILE", "/env.crt"},
                                                  {"LOCOMEM_API_TOKENS", "ops:admin:0123456789abcdefXYZ"}}))
                  .ok());
  EXPECT_EQ(cfg->tls.cert_file, "/env.crt");
  EXPECT_FALSE(cfg->tls.require_client_cert);
  EXPECT_TRUE(cfg->api_tokens_set);
  EXPECT_EQ(cfg->api_tokens, "ops:admin:0123456789abcdefXYZ");
}

TEST(TlsConfig, ValidatesFilesAndKeyMatch) {
  const auto& c = testing::Certs();
  ASSERT_TRUE(c.error.empty()) << c.error;
  EXPECT_TRUE(ValidateTlsServerConfig({c.server_crt, c.server_key, c.ca_crt, true}).ok());
  EXPECT_EQ(ValidateTlsServerConfig({c.server_crt, c.client_key, "", false}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateTlsServerConfig({c.server_crt, "", "", false}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateTlsServerConfig({c.server_crt, c.server_key, "", true}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateTlsServerConfig({"/nonexistent.crt", c.server_key, "", false}).code(),
            StatusCode::kNotFound);
  EXPECT_TRUE(ValidateTlsServerConfig({}).ok());
}

/// A REST request as httplib hands it to a handler: method, path, headers.
httplib::Request RestRequest(std::string method, std::string path, const std::string& token = "") {
  httplib::Request req;
  req.method = std::move(method);
  req.path = std::move(path);
  req.remote_addr = "127.0.0.1";
  if (!token.empty()) req.headers.emplace("Authorization", "Bearer " + token);
  return req;
}

TEST(HttpAdmission, DecidesInStatusesAndNamesTheCaller) {
  TokenStore tokens;
  ASSERT_TRUE(tokens.AddToken("gw", Role::kGateway, "gw-token-0123456789abcdef", {{"site-a-*"}, {}}).ok());
  SecurityConfig cfg;
  cfg.session_rate = {.rate_per_second = 0.01, .burst = 1};
  auto sec = ServerSecurity::Create(cfg, std::move(tokens), "test");
  ASSERT_TRUE(sec.ok()) << sec.status().ToString();

  const Admission none = AdmitHttpRequest(**sec, RestRequest("POST", "/v1/predict"));
  EXPECT_FALSE(none.admitted());
  EXPECT_EQ(none.status.code(), StatusCode::kUnauthenticated);
  EXPECT_EQ(
      AdmitHttpRequest(**sec, RestRequest("GET", "/metrics", "gw-token-0123456789abcdef")).status.code(),
      StatusCode::kPermissionDenied);
  const Admission pub = AdmitHttpRequest(**sec, RestRequest("GET", "/healthz"));
  ASSERT_TRUE(pub.admitted());
  EXPECT_EQ(pub.principal.role, Role::kPublic);

  const Admission gw =
      AdmitHttpRequest(**sec, RestRequest("POST", "/v1/predict", "gw-token-0123456789abcdef"));
  ASSERT_TRUE(gw.admitted()) << gw.status.ToString();
  EXPECT_EQ(gw.principal.name, "gw");
  // The session step takes the admitted caller: no second authentication.
  EXPECT_EQ(AdmitSession(**sec, gw.principal, "site-b-1").status.code(), StatusCode::kPermissionDenied);
  const Admission first = AdmitSession(**sec, gw.principal, "site-a-1");
  ASSERT_TRUE(first.admitted());
  EXPECT_EQ(first.principal.name, "gw");
  const Admission limited = AdmitSession(**sec, gw.principal, "site-a-1");
  EXPECT_EQ(limited.status.code(), StatusCode::kResourceExhausted);
  EXPECT_GT(limited.retry_after_seconds, 0.0);
  EXPECT_TRUE(AdmitSession(**sec, gw.principal, "").admitted()) << "no session, nothing to check";
}

}  // namespace
}  // namespace locomem::security
