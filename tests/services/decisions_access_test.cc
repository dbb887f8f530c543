// Access to the decision records over the service's own API, end to end: the
// real locomem-prediction on loopback with a real SQLite file answers real
// predictions of two gateways, then GET /v1/decisions[/{event_id}] and the
// DecisionService RPCs list and fetch their records as an admin, an auditor
// and each gateway: filters, paging, who sees what, refusals and bad input.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "locomem/digest.h"
#include "locomem/v1/decisions.grpc.pb.h"
#include "prediction_test_util.h"

namespace locomem::testing {
namespace {

using nlohmann::json;

constexpr char kGatewayA[] = "access-gateway-a-token-0123456789";
constexpr char kGatewayB[] = "access-gateway-b-token-0123456789";
constexpr char kAuditor[] = "access-auditor-token-0123456789";
constexpr char kAdmin[] = "access-admin-token-0123456789ab";
constexpr char kAuditorSiteB[] = "access-auditor-b-token-0123456789";  // namespaces: ["site-b"]

// Percent-encodes everything but unreserved characters (a mode's display name has spaces).
std::string UrlEncode(const std::string& v) {
  std::string out;
  for (unsigned char c : v) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

struct Predicted {
  std::string event_id, session, token;
  double t = 0;
};

class DecisionsAccessTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    PredictionServer::Options o;
    o.env["LOCOMEM_API_TOKENS"] = std::string("gw-a:gateway:") + kGatewayA + ",gw-b:gateway:" + kGatewayB +
                                  ",review:auditor:" + kAuditor + ",ops:admin:" + kAdmin;
    // A scoped token needs the token file (the environment's tokens have no scope).
    tokens_dir_ = MakeTempDir("locomem-decisions-tokens");
    std::ofstream(tokens_dir_ + "/tokens.yaml")
        << "tokens:\n  - {name: review-b, role: auditor, token: " << kAuditorSiteB
        << ", namespaces: [site-b]}\n";
    o.env["LOCOMEM_TOKENS_FILE"] = tokens_dir_ + "/tokens.yaml";
    server_ = PredictionServer::Start(o).release();
    if (server_ == nullptr) return;
    // Whole seconds: the time filters below print them exactly.
    t0_ = std::floor(
              std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()) -
          600;
    // Five answers in this order (seq 1-5): gw-a three, gw-b two, various modes.
    const struct {
      const char* session;
      double dt;
      const char* command;
      Mode mode;
      const char* token;
    } plan[] = {
        {"worker-1", 0, "I'm walking forward", Mode::kLevelGround, kGatewayA},
        {"worker-1", 2, "going up the stairs", Mode::kStairAscension, kGatewayA},
        {"worker-2", 4, "climbing down the ladder", Mode::kConstructionLadderDown, kGatewayA},
        {"worker-3", 6, "I'm walking forward", Mode::kLevelGround, kGatewayB},
        {"worker-3", 8, "sitting down now", Mode::kSittingDown, kGatewayB},
    };
    for (const auto& p : plan) {
      auto stub = server_->Stub();
      grpc::ClientContext ctx;
      ctx.set_deadline(DeadlineIn(60));
      ctx.AddMetadata("authorization", std::string("Bearer ") + p.token);
      v1::PredictResult res;
      const grpc::Status s = stub->Predict(&ctx, MakeRequest(p.session, t0_ + p.dt, p.command, p.mode), &res);
      if (!s.ok()) {
        ADD_FAILURE() << s.error_message();
        continue;
      }
      predicted_.push_back({res.event_id(), p.session, p.token, t0_ + p.dt});
    }
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
    predicted_.clear();
    std::error_code ec;
    std::filesystem::remove_all(tokens_dir_, ec);
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr);
    ASSERT_EQ(predicted_.size(), 5u);
  }

  static httplib::Result Get(const std::string& path, const char* token) {
    httplib::Client c("127.0.0.1", server_->http_port());
    c.set_read_timeout(30, 0);
    httplib::Headers h;
    if (token != nullptr) h.emplace("Authorization", std::string("Bearer ") + token);
    return c.Get(path.c_str(), h);
  }
  static json GetJson(const std::string& path, const char* token) {
    auto r = Get(path, token);
    EXPECT_TRUE(r) << path;
    if (!r) return json();
    EXPECT_EQ(r->status, 200) << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  // The error's message after checking its HTTP status and code name.
  static std::string ErrorOf(const std::string& path, const char* token, int http, const std::string& code) {
    auto r = Get(path, token);
    EXPECT_TRUE(r) << path;
    if (!r) return "";
    EXPECT_EQ(r->status, http) << path << ": " << r->body;
    const json b = json::parse(r->body, nullptr, false);
    EXPECT_EQ(b["error"]["status"], code) << r->body;
    return b["error"]["message"].is_string() ? b["error"]["message"].get<std::string>() : "";
  }
  // Every page of `query` (page_size 2) as event ids, with the number of pages.
  static std::vector<std::string> AllPages(const std::string& query, const char* token, int* pages) {
    std::vector<std::string> ids;
    std::string page_token;
    *pages = 0;
    do {
      const json b = GetJson(
          "/v1/decisions?page_size=2" + query + (page_token.empty() ? "" : "&page_token=" + page_token),
          token);
      if (!b.contains("decisions")) break;
      EXPECT_LE(b["decisions"].size(), 2u);
      for (const auto& d : b["decisions"]) ids.push_back(d["event_id"]);
      page_token = b["next_page_token"];
      ++*pages;
    } while (!page_token.empty() && *pages < 10);
    return ids;
  }
  static std::vector<std::string> Ids(const json& page) {
    std::vector<std::string> ids;
    for (const auto& d : page["decisions"]) ids.push_back(d["event_id"]);
    return ids;
  }
  static std::vector<std::string> IdsWhere(const std::function<bool(const Predicted&)>& keep) {
    std::vector<std::string> ids;
    for (const auto& p : predicted_) {
      if (keep(p)) ids.push_back(p.event_id);
    }
    return ids;
  }

  static std::unique_ptr<v1::DecisionService::Stub> DecisionStub() {
    return v1::DecisionService::NewStub(server_->Channel());
  }
  static void Authorize(grpc::ClientContext& ctx, const char* token) {
    ctx.set_deadline(DeadlineIn(30));
    if (token != nullptr) ctx.AddMetadata("authorization", std::string("Bearer ") + token);
  }

  static PredictionServer* server_;
  static std::string tokens_dir_;
  static double t0_;
  static std::vector<Predicted> predicted_;
};
PredictionServer* DecisionsAccessTest::server_ = nullptr;
std::string DecisionsAccessTest::tokens_dir_;
double DecisionsAccessTest::t0_ = 0;
std::vector<Predicted> DecisionsAccessTest::predicted_;

TEST_F(DecisionsAccessTest, AdminListsEveryRecordInCommitOrderAndFetchesOne) {
  const json all = GetJson("/v1/decisions", kAdmin);
  EXPECT_EQ(Ids(all), IdsWhere([](const Predicted&) { return true; }));
  EXPECT_EQ(all["next_page_token"], "");
  std::int64_t seq = 0;
  for (const auto& d : all["decisions"]) {
    EXPECT_EQ(d["seq"].get<std::int64_t>(), ++seq);
    EXPECT_EQ(d["namespace"], "default");
  }

  const Predicted& b = predicted_[1];
  const json one = GetJson("/v1/decisions/" + b.event_id, kAdmin);
  EXPECT_EQ(one["event_id"], b.event_id);
  EXPECT_EQ(one["session_id"], "worker-1");
  EXPECT_EQ(one["principal"], "gw-a");
  EXPECT_DOUBLE_EQ(one["capture_time"].get<double>(), b.t);
  EXPECT_EQ(one["record_sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(one["prev_sha256"], all["decisions"][0]["record_sha256"]);
  EXPECT_TRUE(one.contains("evidence")) << one.dump();

  const std::string unknown = ErrorOf("/v1/decisions/no-such-event", kAdmin, 404, "NOT_FOUND");
  EXPECT_NE(unknown.find("no decision record of event 'no-such-event'"), std::string::npos) << unknown;
}

TEST_F(DecisionsAccessTest, FiltersBySessionTimeModeAndConfirmation) {
  EXPECT_EQ(Ids(GetJson("/v1/decisions?session_id=worker-1", kAdmin)),
            IdsWhere([](const Predicted& p) { return p.session == "worker-1"; }));
  // from inclusive, to exclusive.
  const std::string from = std::to_string(t0_ + 2), to = std::to_string(t0_ + 6);
  EXPECT_EQ(Ids(GetJson("/v1/decisions?from=" + from + "&to=" + to, kAdmin)),
            (std::vector<std::string>{predicted_[1].event_id, predicted_[2].event_id}));
  EXPECT_EQ(Ids(GetJson("/v1/decisions?session_id=worker-1&from=" + from + "&to=" + to, kAdmin)),
            (std::vector<std::string>{predicted_[1].event_id}));

  // Mode and confirmation: compared with what the records themselves say.
  const json all = GetJson("/v1/decisions", kAdmin);
  std::map<std::string, std::vector<std::string>> by_mode;
  std::vector<std::string> confirm, no_confirm;
  for (const auto& d : all["decisions"]) {
    by_mode[d["outcome"]["final_mode"]].push_back(d["event_id"]);
    (d["outcome"]["needs_confirmation"].get<bool>() ? confirm : no_confirm).push_back(d["event_id"]);
  }
  ASSERT_GE(by_mode.size(), 2u) << "the answers should differ in mode: " << all.dump();
  for (const auto& [mode, ids] : by_mode) {
    EXPECT_EQ(Ids(GetJson("/v1/decisions?mode=" + UrlEncode(mode), kAdmin)), ids) << mode;
  }
  EXPECT_EQ(Ids(GetJson("/v1/decisions?needs_confirmation=true", kAdmin)), confirm);
  EXPECT_EQ(Ids(GetJson("/v1/decisions?needs_confirmation=false", kAdmin)), no_confirm);
}

TEST_F(DecisionsAccessTest, PagesNeitherOverlapNorMissRecords) {
  int pages = 0;
  const auto ids = AllPages("", kAdmin, &pages);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(ids, IdsWhere([](const Predicted&) { return true; }));
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), ids.size());
  // With a filter: its own pages.
  const auto worker1 = AllPages("&session_id=worker-1", kAdmin, &pages);
  EXPECT_EQ(pages, 1);
  EXPECT_EQ(worker1, IdsWhere([](const Predicted& p) { return p.session == "worker-1"; }));
}

TEST_F(DecisionsAccessTest, GatewaySeesOnlyItsOwnRecords) {
  int pages = 0;
  EXPECT_EQ(AllPages("", kGatewayA, &pages),
            IdsWhere([](const Predicted& p) { return p.token == kGatewayA; }));
  EXPECT_EQ(AllPages("", kGatewayB, &pages),
            IdsWhere([](const Predicted& p) { return p.token == kGatewayB; }));
  EXPECT_TRUE(Ids(GetJson("/v1/decisions?session_id=worker-3", kGatewayA)).empty());

  const Predicted& others = predicted_[3];  // gw-b's
  EXPECT_EQ(GetJson("/v1/decisions/" + others.event_id, kGatewayB)["principal"], "gw-b");
  const std::string hidden = ErrorOf("/v1/decisions/" + others.event_id, kGatewayA, 404, "NOT_FOUND");
  // The same answer as for an event that does not exist.
  EXPECT_EQ(hidden, "no decision record of event '" + others.event_id + "' in namespace 'default'");

  grpc::ClientContext ctx;
  Authorize(ctx, kGatewayA);
  v1::GetDecisionRequest req;
  req.set_event_id(others.event_id);
  v1::DecisionRecord rec;
  const grpc::Status s = DecisionStub()->GetDecision(&ctx, req, &rec);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();
  EXPECT_TRUE(rec.body().empty());
}

TEST_F(DecisionsAccessTest, AuditorReadsEverythingButMayNotPredictOrAdminister) {
  EXPECT_EQ(Ids(GetJson("/v1/decisions", kAuditor)), IdsWhere([](const Predicted&) { return true; }));
  EXPECT_EQ(GetJson("/v1/decisions/" + predicted_[3].event_id, kAuditor)["principal"], "gw-b");

  httplib::Client c("127.0.0.1", server_->http_port());
  c.set_read_timeout(30, 0);
  httplib::Headers h{{"Authorization", std::string("Bearer ") + kAuditor}};
  auto predict =
      c.Post("/v1/predict", h, R"({"session_id":"worker-1","command":"walk"})", "application/json");
  ASSERT_TRUE(predict);
  EXPECT_EQ(predict->status, 403) << predict->body;
  EXPECT_NE(predict->body.find("has role auditor"), std::string::npos) << predict->body;
  auto end = c.Delete("/v1/sessions/worker-1", h);
  ASSERT_TRUE(end);
  EXPECT_EQ(end->status, 403) << end->body;
  ErrorOf("/v1/sessions/worker-1", kAuditor, 403, "PERMISSION_DENIED");

  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  Authorize(ctx, kAuditor);
  v1::PredictResult res;
  const grpc::Status s =
      stub->Predict(&ctx, MakeRequest("worker-1", t0_ + 20, "walking", Mode::kLevelGround), &res);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  // Nothing was answered, so nothing was recorded.
  EXPECT_EQ(GetJson("/v1/decisions", kAdmin)["decisions"].size(), 5u);
}

TEST_F(DecisionsAccessTest, AnAuditorReadsOnlyTheNamespacesOfItsToken) {
  const std::string denied = ErrorOf("/v1/decisions", kAuditorSiteB, 403, "PERMISSION_DENIED");
  EXPECT_NE(denied.find("'review-b' may not use namespace 'default'"), std::string::npos) << denied;
  ErrorOf("/v1/decisions/" + predicted_[0].event_id, kAuditorSiteB, 403, "PERMISSION_DENIED");
  EXPECT_TRUE(GetJson("/v1/decisions?namespace=site-b", kAuditorSiteB)["decisions"].empty());

  grpc::ClientContext ctx;
  Authorize(ctx, kAuditorSiteB);
  v1::ListDecisionsResponse res;
  const grpc::Status s = DecisionStub()->ListDecisions(&ctx, v1::ListDecisionsRequest(), &res);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  EXPECT_EQ(res.decisions_size(), 0);
}

TEST_F(DecisionsAccessTest, BadParametersAndForgedTokensAreRefusedNamingThem) {
  const struct {
    std::string query, names;
  } cases[] = {
      {"page_size=abc", "page_size"},
      {"page_size=501", "page_size"},
      {"page_size=-1", "page_size"},
      {"mode=flying", "mode"},
      {"from=yesterday", "from"},
      {"to=soon", "to"},
      {"from=20&to=10", "from"},
      {"needs_confirmation=maybe", "needs_confirmation"},
      {"colour=red", "colour"},
      {"session_id=a&session_id=b", "session_id"},
      {"page_token=not-a-token", "page_token"},
      {"page_token=AAAAAAAAAAAAAAAAAAAAAAAAAAAA", "page_token"},
  };
  for (const auto& c : cases) {
    const std::string message = ErrorOf("/v1/decisions?" + c.query, kAdmin, 400, "INVALID_ARGUMENT");
    EXPECT_EQ(message.rfind(c.names + ":", 0), 0u) << c.query << " -> " << message;
  }
  EXPECT_EQ(ErrorOf("/v1/decisions/x?colour=red", kAdmin, 400, "INVALID_ARGUMENT").rfind("colour:", 0), 0u);
  // Identifiers follow the rules of the stored data.
  EXPECT_EQ(
      ErrorOf("/v1/decisions?session_id=a%20b", kAdmin, 400, "INVALID_ARGUMENT").rfind("session_id ", 0), 0u);
  EXPECT_EQ(ErrorOf("/v1/decisions?namespace=a%3Bb", kAdmin, 400, "INVALID_ARGUMENT").rfind("namespace ", 0),
            0u);

  // A real token, used with other filters or by another caller, is refused too.
  const json first = GetJson("/v1/decisions?page_size=2", kAdmin);
  const std::string token = first["next_page_token"];
  ASSERT_FALSE(token.empty());
  EXPECT_EQ(GetJson("/v1/decisions?page_size=2&page_token=" + token, kAdmin)["decisions"][0]["event_id"],
            predicted_[2].event_id);
  ErrorOf("/v1/decisions?page_size=2&session_id=worker-1&page_token=" + token, kAdmin, 400,
          "INVALID_ARGUMENT");
  ErrorOf("/v1/decisions?page_size=2&page_token=" + token, kGatewayA, 400, "INVALID_ARGUMENT");
  // One altered character.
  std::string altered = token;
  altered[3] = altered[3] == 'A' ? 'B' : 'A';
  EXPECT_NE(
      ErrorOf("/v1/decisions?page_token=" + altered, kAdmin, 400, "INVALID_ARGUMENT").find("page_token"),
      std::string::npos);
}

TEST_F(DecisionsAccessTest, UnauthenticatedCallersAreRefused) {
  ErrorOf("/v1/decisions", nullptr, 401, "UNAUTHENTICATED");
  ErrorOf("/v1/decisions/" + predicted_[0].event_id, nullptr, 401, "UNAUTHENTICATED");
  ErrorOf("/v1/decisions", "wrong-token-0123456789abcdef", 401, "UNAUTHENTICATED");
  grpc::ClientContext ctx;
  Authorize(ctx, nullptr);
  v1::ListDecisionsResponse res;
  const grpc::Status s = DecisionStub()->ListDecisions(&ctx, v1::ListDecisionsRequest(), &res);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
  EXPECT_EQ(res.decisions_size(), 0);
}

TEST_F(DecisionsAccessTest, GrpcListsPagesFiltersAndCarriesTheHashedBody) {
  auto stub = DecisionStub();
  std::vector<std::string> ids;
  std::string page_token;
  int pages = 0;
  do {
    grpc::ClientContext ctx;
    Authorize(ctx, kAuditor);
    v1::ListDecisionsRequest req;
    req.set_page_size(2);
    req.set_page_token(page_token);
    v1::ListDecisionsResponse res;
    const grpc::Status s = stub->ListDecisions(&ctx, req, &res);
    ASSERT_TRUE(s.ok()) << s.error_message();
    for (const auto& d : res.decisions()) {
      ids.push_back(d.event_id());
      // The body is the stored one: the chain hash can be checked from the message alone.
      EXPECT_EQ(Sha256Hex(d.prev_sha256() + "\n" + d.body()), d.record_sha256()) << d.event_id();
      EXPECT_NE(d.body().find("\"event_id\":\"" + d.event_id() + "\""), std::string::npos);
    }
    page_token = res.next_page_token();
    ++pages;
  } while (!page_token.empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(ids, IdsWhere([](const Predicted&) { return true; }));

  grpc::ClientContext ctx;
  Authorize(ctx, kGatewayB);
  v1::ListDecisionsRequest req;
  req.set_session_id("worker-3");
  req.set_from(t0_ + 7);
  v1::ListDecisionsResponse res;
  ASSERT_TRUE(stub->ListDecisions(&ctx, req, &res).ok());
  ASSERT_EQ(res.decisions_size(), 1);
  EXPECT_EQ(res.decisions(0).event_id(), predicted_[4].event_id);
  EXPECT_EQ(res.decisions(0).principal(), "gw-b");

  for (const auto& [token, size] : {std::pair<std::string, int>{"forged", 0}, {"", 9999}}) {
    grpc::ClientContext bad;
    Authorize(bad, kAdmin);
    v1::ListDecisionsRequest r;
    r.set_page_token(token);
    r.set_page_size(size);
    const grpc::Status s = stub->ListDecisions(&bad, r, &res);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find(token.empty() ? "page_size" : "page_token"), std::string::npos)
        << s.error_message();
  }
  grpc::ClientContext one;
  Authorize(one, kAdmin);
  v1::GetDecisionRequest get;
  get.set_event_id(predicted_[0].event_id);
  v1::DecisionRecord rec;
  ASSERT_TRUE(stub->GetDecision(&one, get, &rec).ok());
  EXPECT_EQ(rec.seq(), 1);
  EXPECT_EQ(rec.session_id(), "worker-1");
  EXPECT_EQ(rec.principal(), "gw-a");
}

// A service that keeps no records says so, on both transports.
TEST(DecisionsAccessOff, WithoutRecordsTheRoutesAndRpcsAreUnimplemented) {
  const std::string dir = MakeTempDir("locomem-decisions-off");
  const std::string config = dir + "/prediction.yaml";
  std::ofstream(config) << "decisions:\n  enabled: false\n";
  PredictionServer::Options o;
  o.extra_args = {"--config", config};
  auto server = PredictionServer::Start(o);
  ASSERT_NE(server, nullptr);
  httplib::Client c("127.0.0.1", server->http_port());
  auto r = c.Get("/v1/decisions");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 501) << r->body;
  EXPECT_NE(r->body.find("keeps no decision records: decisions.enabled is false"), std::string::npos)
      << r->body;
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::GetDecisionRequest req;
  req.set_event_id("e1");
  v1::DecisionRecord rec;
  const grpc::Status s = v1::DecisionService::NewStub(server->Channel())->GetDecision(&ctx, req, &rec);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNIMPLEMENTED) << s.error_message();
}

}  // namespace
}  // namespace locomem::testing
