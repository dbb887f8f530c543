// Decision records with a remote memory, end to end over real binaries on
// loopback: locomem-prediction (gateway and auditor tokens) in front of a
// real locomem-memory (admin link token) over a real SQLite file. The memory
// service stores each record with its event; the prediction service answers
// GET /v1/decisions and DecisionService from there, links feedback there,
// and the real `locomem decisions` verifies the memory's file.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "locomem/digest.h"
#include "locomem/v1/decisions.grpc.pb.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "prediction_test_util.h"
#include "support/ports.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

using nlohmann::json;

constexpr char kLink[] = "remote-memory-link-token-0123456789";
constexpr char kGatewayA[] = "remote-gateway-a-token-0123456789";
constexpr char kGatewayB[] = "remote-gateway-b-token-0123456789";
constexpr char kAuditor[] = "remote-auditor-token-0123456789";
constexpr char kSiteBAdmin[] = "remote-site-b-admin-token-0123456789";  // memory token, namespaces: [site-b]

class DecisionsRemoteMemoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("locomem-decisions-remote");
    memory_db_ = dir_ + "/memory.db";
    ChildProcess::Options m;
    m.path = BinaryPath("services/memory/locomem-memory");
    memory_address_ = LoopbackAddress(PickFreePort());
    m.args = {"--listen", memory_address_, "--db", memory_db_};
    m.env["LOCOMEM_API_TOKENS"] = std::string("link:admin:") + kLink;
    // A scoped token needs the token file (the environment's tokens have no scope).
    std::ofstream(dir_ + "/memory-tokens.yaml")
        << "tokens:\n  - {name: site-b-ops, role: admin, token: " << kSiteBAdmin
        << ", namespaces: [site-b]}\n";
    m.env["LOCOMEM_TOKENS_FILE"] = dir_ + "/memory-tokens.yaml";
    m.log_file = dir_ + "/memory.log";
    std::string error;
    memory_ = ChildProcess::Start(m, &error);
    ASSERT_NE(memory_, nullptr) << error;
    ASSERT_TRUE(
        WaitUntil([&] { return HealthStatus(memory_address_) == "SERVING"; }, std::chrono::seconds(30)))
        << memory_->Log();

    PredictionServer::Options p;
    p.memory = memory_address_;
    p.env["LOCOMEM_MEMORY_TOKEN"] = kLink;
    p.env["LOCOMEM_API_TOKENS"] = std::string("gw-a:gateway:") + kGatewayA + ",gw-b:gateway:" + kGatewayB +
                                  ",review:auditor:" + kAuditor;
    prediction_ = PredictionServer::Start(p);
    ASSERT_NE(prediction_, nullptr);
  }

  /// One answer; `condition` NO_MEM writes no LTM event (its record goes alone, AddDecision).
  std::string Predict(const std::string& session, double t, Mode mode, const char* token,
                      v1::Condition condition = v1::CONDITION_UNSPECIFIED) {
    auto stub = prediction_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    ctx.AddMetadata("authorization", std::string("Bearer ") + token);
    v1::PredictRequest req = MakeRequest(session, t, "I'm walking forward", mode);
    req.set_condition(condition);
    v1::PredictResult res;
    const grpc::Status s = stub->Predict(&ctx, req, &res);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_TRUE(res.fallback_reason().find("decision record not written") == std::string::npos)
        << res.fallback_reason();
    return res.event_id();
  }

  httplib::Result Get(const std::string& path, const char* token) {
    httplib::Client c("127.0.0.1", prediction_->http_port());
    c.set_read_timeout(30, 0);
    httplib::Headers h;
    if (token != nullptr) h.emplace("Authorization", std::string("Bearer ") + token);
    return c.Get(path.c_str(), h);
  }
  json GetJson(const std::string& path, const char* token, int status = 200) {
    auto r = Get(path, token);
    EXPECT_TRUE(r) << path;
    if (!r) return json();
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    return json::parse(r->body, nullptr, false);
  }
  static std::vector<std::string> Ids(const json& page) {
    std::vector<std::string> ids;
    for (const auto& d : page["decisions"]) ids.push_back(d["event_id"]);
    return ids;
  }
  ChildRun Cli(const std::vector<std::string>& args, const std::string& name) {
    std::vector<std::string> argv{"decisions", "--db", memory_db_};
    argv.insert(argv.end(), args.begin(), args.end());
    return RunToExit(ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"), argv),
                     dir_ + "/" + name, std::chrono::seconds(60));
  }

  std::string dir_, memory_db_, memory_address_;
  std::unique_ptr<ChildProcess> memory_;
  std::unique_ptr<PredictionServer> prediction_;
};

TEST_F(DecisionsRemoteMemoryTest, TheMemoryServiceKeepsTheRecordsThePredictionServiceServes) {
  const double t0 =
      std::floor(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()) -
      300;
  std::vector<std::string> a, b;
  a.push_back(Predict("worker-1", t0, Mode::kLevelGround, kGatewayA));
  a.push_back(Predict("worker-1", t0 + 2, Mode::kStairAscension, kGatewayA));
  b.push_back(Predict("worker-2", t0 + 4, Mode::kLevelGround, kGatewayB));
  a.push_back(Predict("worker-1", t0 + 6, Mode::kLevelGround, kGatewayA, v1::NO_MEM));
  const std::vector<std::string> all{a[0], a[1], b[0], a[2]};

  // REST: the auditor sees every record in commit order, each gateway its own.
  const json every = GetJson("/v1/decisions", kAuditor);
  EXPECT_EQ(Ids(every), all);
  std::int64_t seq = 0;
  for (const auto& d : every["decisions"]) EXPECT_EQ(d["seq"].get<std::int64_t>(), ++seq);
  EXPECT_EQ(Ids(GetJson("/v1/decisions", kGatewayA)), a);
  EXPECT_EQ(Ids(GetJson("/v1/decisions?session_id=worker-2", kGatewayB)), b);
  EXPECT_EQ(Ids(GetJson("/v1/decisions?session_id=worker-2", kGatewayA)), std::vector<std::string>{});
  const json mine = GetJson("/v1/decisions/" + a[1], kGatewayA);
  EXPECT_EQ(mine["principal"], "gw-a");
  EXPECT_EQ(mine["event_id"], a[1]);
  EXPECT_EQ(mine["session_id"], "worker-1");
  EXPECT_EQ(mine["seq"], 2);
  GetJson("/v1/decisions/" + b[0], kGatewayA, 404);  // another's record is answered as absent
  // Pages over the remote reads neither overlap nor miss.
  const json first = GetJson("/v1/decisions?page_size=3", kAuditor);
  ASSERT_EQ(first["decisions"].size(), 3u);
  const json second = GetJson(
      "/v1/decisions?page_size=3&page_token=" + first["next_page_token"].get<std::string>(), kAuditor);
  EXPECT_EQ(Ids(second), std::vector<std::string>{a[2]});
  EXPECT_EQ(second["decisions"][0]["condition"], "nomem") << second.dump();

  // gRPC DecisionService: the body as stored, its hash checkable by the client.
  {
    auto stub = v1::DecisionService::NewStub(prediction_->Channel());
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kGatewayB);
    v1::ListDecisionsRequest req;
    v1::ListDecisionsResponse resp;
    const grpc::Status s = stub->ListDecisions(&ctx, req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(resp.decisions_size(), 1);
    const auto& d = resp.decisions(0);
    EXPECT_EQ(d.event_id(), b[0]);
    EXPECT_EQ(d.principal(), "gw-b");
    EXPECT_EQ(d.seq(), 3);
    EXPECT_EQ(Sha256Hex(d.prev_sha256() + "\n" + d.body()), d.record_sha256());
  }

  // Feedback through the prediction service is linked to the record in the memory's store.
  {
    auto stub = prediction_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kGatewayA);
    v1::FeedbackRequest fb;
    fb.set_event_id(a[1]);
    fb.set_session_id("worker-1");
    fb.set_confirmed_mode(v1::STAIR_DESCENSION);
    v1::FeedbackResponse out;
    const grpc::Status s = stub->SubmitFeedback(&ctx, fb, &out);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const json corrected = GetJson("/v1/decisions/" + a[1], kAuditor);
  ASSERT_EQ(corrected["feedback"].size(), 1u) << corrected.dump();
  EXPECT_EQ(corrected["feedback"][0]["decision_seq"], 2);
  EXPECT_EQ(corrected["feedback"][0]["decision_sha256"], corrected["record_sha256"]);
  EXPECT_EQ(corrected["feedback"][0]["principal"], "gw-a");

  // The memory's own file holds the chain, each record beside its event (the NoMem one alone).
  const ChildRun verified = Cli({"verify"}, "verify");
  EXPECT_EQ(verified.code, 0) << verified.out << verified.err;
  EXPECT_NE(verified.out.find("OK: 4 records in 1 namespaces"), std::string::npos) << verified.out;
  const ChildRun shown = Cli({"show", a[1]}, "show");
  EXPECT_EQ(shown.code, 0) << shown.err;
  EXPECT_NE(shown.out.find("on record seq 2"), std::string::npos) << shown.out;

  // The memory service's decision RPCs keep its access rules: no token, no records.
  {
    auto channel = grpc::CreateChannel(memory_address_, grpc::InsecureChannelCredentials());
    auto stub = v1::MemoryService::NewStub(channel);
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::GetStoredDecisionRequest req;
    req.set_event_id(a[0]);
    v1::DecisionRecord resp;
    EXPECT_EQ(stub->GetDecision(&ctx, req, &resp).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    grpc::ClientContext bad;
    bad.set_deadline(DeadlineIn(30));
    bad.AddMetadata("authorization", std::string("Bearer ") + kLink);
    v1::AddDecisionRequest write;
    write.mutable_decision()->set_body("{not a record");
    v1::AddDecisionResponse out;
    EXPECT_EQ(stub->AddDecision(&bad, write, &out).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    // An admin of another namespace may not read this one's records.
    grpc::ClientContext scoped;
    scoped.set_deadline(DeadlineIn(30));
    scoped.AddMetadata("authorization", std::string("Bearer ") + kSiteBAdmin);
    EXPECT_EQ(stub->GetDecision(&scoped, req, &resp).error_code(), grpc::StatusCode::PERMISSION_DENIED);
    // A record sent with an event must name that event; nothing is stored.
    grpc::ClientContext mismatch;
    mismatch.set_deadline(DeadlineIn(30));
    mismatch.AddMetadata("authorization", std::string("Bearer ") + kLink);
    grpc::ClientContext get;
    get.set_deadline(DeadlineIn(30));
    get.AddMetadata("authorization", std::string("Bearer ") + kLink);
    v1::GetLtmEventRequest which;
    which.set_id(a[0]);
    v1::GetLtmEventResponse stored;
    ASSERT_TRUE(stub->GetLtmEvent(&get, which, &stored).ok());
    v1::AddLtmEventRequest add;
    *add.mutable_event() = stored.event();
    add.mutable_event()->set_id("evt-forged");
    grpc::ClientContext body_ctx;
    body_ctx.set_deadline(DeadlineIn(30));
    body_ctx.AddMetadata("authorization", std::string("Bearer ") + kLink);
    v1::DecisionRecord original;
    ASSERT_TRUE(stub->GetDecision(&body_ctx, req, &original).ok());
    add.mutable_decision()->set_body(original.body());  // names a[0], not evt-forged
    v1::AddLtmEventResponse added;
    EXPECT_EQ(stub->AddLtmEvent(&mismatch, add, &added).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    grpc::ClientContext after;
    after.set_deadline(DeadlineIn(30));
    after.AddMetadata("authorization", std::string("Bearer ") + kLink);
    which.set_id("evt-forged");
    EXPECT_EQ(stub->GetLtmEvent(&after, which, &stored).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  EXPECT_TRUE(memory_->Running()) << memory_->Log();
}

}  // namespace
}  // namespace locomem::testing
