// The REAL locomem-prediction binary (with a real locomem-memory behind it,
// so that what was stored can be read back) with API tokens from a token file
// and from the environment: every gRPC RPC and every REST route with no
// token, a wrong token, a gateway token (its sessions / not its sessions) and
// the admin token; refused calls store nothing (memory sessions, LTM events
// and labels unchanged). Runs on plaintext (Admit() is the enforcement point)
// and on TLS (the auth processor refuses before dispatch).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "cert_fixture.h"
#include "service_launch.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;
constexpr char kWrongToken[] = "wrong-token-0123456789abcdef";

struct MemoryCounts {
  int sessions = 0;
  long long events = 0;
  long long labelled = 0;
};

/// What the memory service holds (it runs without access control here).
MemoryCounts Counts(const std::shared_ptr<grpc::Channel>& memory) {
  auto stub = v1::MemoryService::NewStub(memory);
  MemoryCounts c;
  {
    auto ctx = CallContext("");
    v1::ListSessionsRequest req;
    v1::ListSessionsResponse resp;
    EXPECT_TRUE(stub->ListSessions(ctx.get(), req, &resp).ok());
    c.sessions = resp.sessions_size();
  }
  auto ctx = CallContext("");
  v1::GetLtmStatsRequest req;
  v1::GetLtmStatsResponse resp;
  EXPECT_TRUE(stub->GetLtmStats(ctx.get(), req, &resp).ok());
  for (const auto& ns : resp.namespaces()) {
    c.events += ns.events();
    c.labelled += ns.labelled();
  }
  return c;
}

void ExpectSame(const MemoryCounts& before, const MemoryCounts& after, const std::string& what) {
  EXPECT_EQ(after.sessions, before.sessions) << what << " stored an STM session";
  EXPECT_EQ(after.events, before.events) << what << " stored an LTM event";
  EXPECT_EQ(after.labelled, before.labelled) << what << " labelled an LTM event";
}

class PredictionAuth : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Certs().error.empty()) << Certs().error;
    tls_ = GetParam() ? TestClientTls() : security::TlsClientConfig{};
    memory_ = StartMemoryService({});
    ASSERT_TRUE(memory_);
    memory_channel_ = memory_->Channel({});
    Launch l;
    l.memory = memory_->grpc_address();
    l.probe_tls = tls_;
    const std::string dir = MakeTempDir("locomem-auth");
    l.config_yaml =
        "security:\n  tokens_file: " + WriteTokenFile(dir) + "\n" + (GetParam() ? ServerTlsYaml() : "");
    // A fourth token from the environment only (never in a config file).
    l.env = {{"LOCOMEM_API_TOKENS", std::string("env-ops:admin:") + kEnvAdminToken}};
    prediction_ = StartPredictionService(l);
    ASSERT_TRUE(prediction_);
    stub_ = v1::PredictionService::NewStub(prediction_->Channel(tls_));
  }
  void TearDown() override {
    if (prediction_) {
      EXPECT_EQ(prediction_->process->Terminate(), 0) << prediction_->Log();
    }
  }

  grpc::Status Predict(const std::string& token, const std::string& session,
                       v1::PredictResult* out = nullptr) {
    v1::PredictResult local;
    auto ctx = CallContext(token);
    return stub_->Predict(ctx.get(), PredictRequestFor(session, ++ts_, Mode::kLevelGround),
                          out ? out : &local);
  }
  /// One event on a stream: the stream's status when the call itself was
  /// refused (TLS: auth processor), else the event's error code (plaintext:
  /// Admit per message, the stream stays open) or OK.
  StatusCode Stream(const std::string& token, const std::string& session) {
    auto ctx = CallContext(token);
    auto stream = stub_->StreamPredict(ctx.get());
    const bool wrote = stream->Write(PredictRequestFor(session, ++ts_, Mode::kLevelGround));
    stream->WritesDone();
    v1::PredictResult r;
    int code = -1;
    while (stream->Read(&r)) {
      if (code < 0) code = r.has_error() ? r.error().code() : 0;
    }
    const grpc::Status s = stream->Finish();
    if (!s.ok()) return s.error_code();
    EXPECT_TRUE(wrote);
    EXPECT_GE(code, 0) << "no result on the stream";
    return static_cast<StatusCode>(code);
  }
  StatusCode GetSession(const std::string& token, const std::string& session) {
    auto ctx = CallContext(token);
    v1::GetSessionRequest req;
    req.set_session_id(session);
    v1::GetSessionResponse resp;
    return stub_->GetSession(ctx.get(), req, &resp).error_code();
  }
  StatusCode EndSession(const std::string& token, const std::string& session) {
    auto ctx = CallContext(token);
    v1::EndSessionRequest req;
    req.set_session_id(session);
    v1::EndSessionResponse resp;
    return stub_->EndSession(ctx.get(), req, &resp).error_code();
  }
  StatusCode Feedback(const std::string& token, const std::string& session, const std::string& event_id) {
    auto ctx = CallContext(token);
    v1::FeedbackRequest req;
    req.set_session_id(session);
    req.set_event_id(event_id);
    req.set_confirmed_mode(v1::LEVEL_GROUND_NAVIGATION);
    v1::FeedbackResponse resp;
    return stub_->SubmitFeedback(ctx.get(), req, &resp).error_code();
  }
  httplib::Result Rest(const std::string& method, const std::string& path, const std::string& token,
                       const std::string& body = "") {
    auto client = prediction_->Http(tls_);
    if (!client) return httplib::Result(nullptr, httplib::Error::Unknown);
    if (method == "GET") return client->Get(path, Bearer(token));
    if (method == "DELETE") return client->Delete(path, Bearer(token));
    return client->Post(path, Bearer(token), body, "application/json");
  }
  int RestStatus(const std::string& method, const std::string& path, const std::string& token,
                 const std::string& body = "") {
    auto r = Rest(method, path, token, body);
    return r ? r->status : -1;
  }

  static constexpr char kEnvAdminToken[] = "env-admin-token-0123456789abcdef";
  security::TlsClientConfig tls_;
  std::unique_ptr<Service> memory_, prediction_;
  std::shared_ptr<grpc::Channel> memory_channel_;
  std::unique_ptr<v1::PredictionService::Stub> stub_;
  double ts_ = 1000.0;
};

TEST_P(PredictionAuth, EveryGrpcRpcRefusesWithoutTokenAndByRoleAndStoresNothing) {
  const MemoryCounts empty = Counts(memory_channel_);
  const std::string s = "site-a-w1";
  // Refused calls of every RPC, before anything is stored.
  for (const std::string& token : {std::string(), std::string(kWrongToken)}) {
    SCOPED_TRACE(token.empty() ? "no token" : "wrong token");
    EXPECT_EQ(Predict(token, s).error_code(), StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(Stream(token, s), StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(GetSession(token, s), StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(EndSession(token, s), StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(Feedback(token, s, "evt-1"), StatusCode::UNAUTHENTICATED);
  }
  // gw-b may only use "site-b-*" sessions; gateways may not read or clear sessions.
  EXPECT_EQ(Predict(kSiteBToken, s).error_code(), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(Stream(kSiteBToken, s), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(GetSession(kGatewayToken, s), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(EndSession(kGatewayToken, s), StatusCode::PERMISSION_DENIED);
  ExpectSame(empty, Counts(memory_channel_), "a refused call");
  EXPECT_EQ(GetSession(kAdminToken, s), StatusCode::NOT_FOUND) << "a refused Predict reached the session";

  // Allowed: the gateway predicts and streams for its sessions.
  v1::PredictResult first;
  const grpc::Status ok = Predict(kGatewayToken, s, &first);
  ASSERT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_FALSE(first.degraded()) << first.fallback_reason();
  EXPECT_EQ(Stream(kGatewayToken, s), StatusCode::OK);
  EXPECT_EQ(Stream(kSiteBToken, "site-b-w9"), StatusCode::OK);
  const MemoryCounts stored = Counts(memory_channel_);
  EXPECT_EQ(stored.sessions, 2);
  EXPECT_EQ(stored.events, 3);

  // Feedback: refused ones label nothing; the gateway's own and the admin's do.
  EXPECT_EQ(Feedback("", s, first.event_id()), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Feedback(kWrongToken, s, first.event_id()), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Feedback(kSiteBToken, s, first.event_id()), StatusCode::PERMISSION_DENIED);
  ExpectSame(stored, Counts(memory_channel_), "a refused SubmitFeedback");
  EXPECT_EQ(Feedback(kGatewayToken, s, first.event_id()), StatusCode::OK);
  EXPECT_EQ(Counts(memory_channel_).labelled, 1);
  EXPECT_EQ(Feedback(kAdminToken, s, first.event_id()), StatusCode::OK);

  // Admin: everything; a token from LOCOMEM_API_TOKENS works like one from the file.
  EXPECT_EQ(GetSession(kAdminToken, s), StatusCode::OK);
  EXPECT_EQ(GetSession(kEnvAdminToken, s), StatusCode::OK);
  EXPECT_TRUE(Predict(kAdminToken, "any-session").ok());
  EXPECT_EQ(EndSession(kGatewayToken, s), StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(GetSession(kAdminToken, s), StatusCode::OK) << "a refused EndSession cleared the session";
  EXPECT_EQ(EndSession(kAdminToken, s), StatusCode::OK);
  EXPECT_EQ(GetSession(kAdminToken, s), StatusCode::NOT_FOUND);
}

TEST_P(PredictionAuth, EveryRestRouteRefusesWithoutTokenAndByRoleAndStoresNothing) {
  const MemoryCounts empty = Counts(memory_channel_);
  const std::string s = "site-a-w2";
  const std::string body = PredictJsonFor(s, 2000, Mode::kLevelGround);
  const std::string feedback =
      R"({"session_id":"site-a-w2","event_id":"x","confirmed_mode_name":"Level-Ground Navigation"})";
  for (const std::string& token : {std::string(), std::string(kWrongToken)}) {
    SCOPED_TRACE(token.empty() ? "no token" : "wrong token");
    auto r = Rest("POST", "/v1/predict", token, body);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401);
    EXPECT_EQ(r->get_header_value("WWW-Authenticate").rfind("Bearer", 0), 0u);
    EXPECT_NE(r->body.find("\"status\":\"UNAUTHENTICATED\""), std::string::npos) << r->body;
    EXPECT_EQ(RestStatus("POST", "/v1/feedback", token, feedback), 401);
    EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, token), 401);
    EXPECT_EQ(RestStatus("DELETE", "/v1/sessions/" + s, token), 401);
    EXPECT_EQ(RestStatus("GET", "/metrics", token), 401);
    EXPECT_EQ(RestStatus("GET", "/v1/not-a-route", token), 401) << "unlisted routes need admin";
  }
  // Public.
  EXPECT_EQ(RestStatus("GET", "/healthz", ""), 200);
  EXPECT_EQ(RestStatus("GET", "/readyz", ""), 200);
  // Wrong role or session.
  auto denied = Rest("POST", "/v1/predict", kSiteBToken, body);
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->status, 403);
  EXPECT_NE(denied->body.find("\"status\":\"PERMISSION_DENIED\""), std::string::npos) << denied->body;
  EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, kGatewayToken), 403);
  EXPECT_EQ(RestStatus("DELETE", "/v1/sessions/" + s, kGatewayToken), 403);
  EXPECT_EQ(RestStatus("GET", "/metrics", kGatewayToken), 403);
  ExpectSame(empty, Counts(memory_channel_), "a refused REST call");
  EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, kAdminToken), 404);

  auto predicted = Rest("POST", "/v1/predict", kGatewayToken, body);
  ASSERT_TRUE(predicted);
  ASSERT_EQ(predicted->status, 200) << predicted->body;
  const auto event_pos = predicted->body.find("\"eventId\":\"");
  ASSERT_NE(event_pos, std::string::npos) << predicted->body;
  const std::string event_id =
      predicted->body.substr(event_pos + 11, predicted->body.find('"', event_pos + 11) - event_pos - 11);
  const MemoryCounts stored = Counts(memory_channel_);
  EXPECT_EQ(stored.events, 1);
  const std::string fb = R"({"session_id":")" + s + R"(","event_id":")" + event_id +
                         R"(","confirmed_mode_name":"Level-Ground Navigation"})";
  EXPECT_EQ(RestStatus("POST", "/v1/feedback", "", fb), 401);
  EXPECT_EQ(RestStatus("POST", "/v1/feedback", kSiteBToken, fb), 403);
  ExpectSame(stored, Counts(memory_channel_), "a refused feedback");
  EXPECT_EQ(RestStatus("POST", "/v1/feedback", kGatewayToken, fb), 200);
  EXPECT_EQ(Counts(memory_channel_).labelled, 1);

  EXPECT_EQ(RestStatus("GET", "/metrics", kAdminToken), 200);
  EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, kAdminToken), 200);
  EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, kEnvAdminToken), 200);
  EXPECT_EQ(RestStatus("POST", "/v1/predict", kAdminToken, PredictJsonFor("other", 2001, Mode::kLevelGround)),
            200);
  EXPECT_EQ(RestStatus("DELETE", "/v1/sessions/" + s, kAdminToken), 200);
  EXPECT_EQ(RestStatus("GET", "/v1/sessions/" + s, kAdminToken), 404);
}

INSTANTIATE_TEST_SUITE_P(Transport, PredictionAuth, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Tls" : "Plaintext"; });

}  // namespace
}  // namespace locomem::testing
