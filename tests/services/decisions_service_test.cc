// Decision records end to end: the real locomem-prediction on loopback
// records every answer in its embedded database (with the caller's token
// name); the real `locomem decisions` reads that file while the service runs,
// lists, shows, exports and verifies it, and names the record edited in the
// file behind its back.
#include <gtest/gtest.h>
#include <httplib.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "decisions_fixture.h"
#include "locomem/v1/decisions.grpc.pb.h"

namespace locomem::testing {
namespace {

TEST_F(DecisionsServiceTest, EveryAnswerIsRecordedAndTheToolsReadAndVerifyIt) {
  const double t0 =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - 60;
  const std::string a = Predict("worker-1", t0, "I'm walking forward", Mode::kLevelGround);
  const std::string b =
      Predict("worker-1", t0 + 2, "climbing down the ladder", Mode::kConstructionLadderDown);
  const std::string c = Predict("worker-2", t0 + 3, "going up the stairs", Mode::kStairAscension);
  const std::string c_grid = last_grid_sha256_;
  ASSERT_FALSE(a.empty());

  // Read while the service runs (the tool takes no lock).
  CliRun verify = Cli({"verify"});
  EXPECT_EQ(verify.code, 0) << verify.out;
  EXPECT_NE(verify.out.find("OK: 3 records in 1 namespaces"), std::string::npos) << verify.out;
  EXPECT_NE(verify.out.find("head default seq 3 "), std::string::npos) << verify.out;

  CliRun list = Cli({"list", "--session", "worker-1"});
  EXPECT_EQ(list.code, 0) << list.out;
  EXPECT_NE(list.out.find(a), std::string::npos) << list.out;
  EXPECT_NE(list.out.find(b), std::string::npos) << list.out;
  EXPECT_EQ(list.out.find(c), std::string::npos) << list.out;

  CliRun show = Cli({"show", b});
  EXPECT_EQ(show.code, 0) << show.out;
  EXPECT_NE(show.out.find("principal:          gw-a"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("session:            worker-1"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("fused"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("grid sha256:        "), std::string::npos) << show.out;
  EXPECT_EQ(show.out.find("grid sha256:        -"), std::string::npos) << show.out;

  CliRun jsonl = Cli({"export", "--format", "jsonl"});
  EXPECT_EQ(jsonl.code, 0) << jsonl.out;
  EXPECT_EQ(std::count(jsonl.out.begin(), jsonl.out.end(), '\n'), 3);
  EXPECT_NE(jsonl.out.find("\"record_sha256\":"), std::string::npos);
  EXPECT_NE(jsonl.out.find("\"config_hash\":\""), std::string::npos);

  CliRun csv = Cli({"export", "--format", "csv", "--session", "worker-2"});
  EXPECT_EQ(csv.code, 0) << csv.out;
  EXPECT_EQ(csv.out.rfind("namespace,seq,event_id,", 0), 0u) << csv.out;
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 2) << csv.out;
  EXPECT_NE(csv.out.find(c), std::string::npos);
  // The record names the grid by the SHA-256 of the bytes the caller sent.
  EXPECT_NE(csv.out.find(c_grid), std::string::npos) << c_grid << " in " << csv.out;

  // Feedback on b is linked to its record, and `show` prints both.
  {
    auto stub = server_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kGatewayToken);
    v1::FeedbackRequest fb;
    fb.set_event_id(b);
    fb.set_session_id("worker-1");
    fb.set_confirmed_mode(v1::STAIR_DESCENSION);
    v1::FeedbackResponse out;
    const grpc::Status s = stub->SubmitFeedback(&ctx, fb, &out);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  CliRun corrected = Cli({"show", b});
  EXPECT_EQ(corrected.code, 0) << corrected.out;
  EXPECT_NE(corrected.out.find("feedback:           Stair Descension, by gw-a at "), std::string::npos)
      << corrected.out;
  EXPECT_NE(corrected.out.find("on record seq 2"), std::string::npos) << corrected.out;
  // The API's reads of the record carry its feedback too.
  {
    auto stub = v1::DecisionService::NewStub(server_->Channel());
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kGatewayToken);
    v1::GetDecisionRequest get;
    get.set_event_id(b);
    v1::DecisionRecord record;
    const grpc::Status s = stub->GetDecision(&ctx, get, &record);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(record.feedback_size(), 1);
    EXPECT_EQ(record.feedback(0).confirmed_mode(), v1::STAIR_DESCENSION);
    EXPECT_EQ(record.feedback(0).principal(), "gw-a");
    EXPECT_EQ(record.feedback(0).decision_seq(), 2);
    EXPECT_EQ(record.feedback(0).decision_sha256(), record.record_sha256());
  }
  {
    httplib::Client http("127.0.0.1", server_->http_port());
    auto r = http.Get(("/v1/decisions/" + b).c_str(),
                      httplib::Headers{{"Authorization", std::string("Bearer ") + kGatewayToken}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const auto j = nlohmann::json::parse(r->body);
    ASSERT_EQ(j["feedback"].size(), 1u) << r->body;
    EXPECT_EQ(j["feedback"][0]["confirmed_mode"], "Stair Descension");
    EXPECT_EQ(j["feedback"][0]["decision_sha256"], j["record_sha256"]);
    auto a_read = http.Get(("/v1/decisions/" + a).c_str(),
                           httplib::Headers{{"Authorization", std::string("Bearer ") + kGatewayToken}});
    ASSERT_TRUE(a_read);
    EXPECT_EQ(nlohmann::json::parse(a_read->body)["feedback"].size(), 0u) << a_read->body;
  }

  CliRun unknown = Cli({"show", "no-such-event"});
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.out.find("NOT_FOUND"), std::string::npos) << unknown.out;

  // Edited behind the service's back: verify names the record.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  ASSERT_EQ(
      sqlite3_exec(db, "UPDATE decisions SET body = replace(body, 'worker-1', 'worker-9') WHERE seq = 2",
                   nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  CliRun broken = Cli({"verify"});
  EXPECT_EQ(broken.code, 3) << broken.out;
  EXPECT_NE(broken.out.find("record seq 2 (event " + b + ")"), std::string::npos) << broken.out;
}

TEST_F(DecisionsServiceTest, HelpNamesEverySubcommand) {
  CliRun help = Cli({"--help"});
  EXPECT_EQ(help.code, 0) << help.out;
  for (const char* sub : {"list", "show", "export", "verify", "inputs", "prune-inputs", "report", "replay"}) {
    EXPECT_NE(help.out.find(sub), std::string::npos) << sub << " in " << help.out;
  }
}

class DecisionInputsServiceTest : public DecisionsServiceTest {
 protected:
  void SetUp() override { StartServer("  keep_inputs: safety_critical\n"); }
};

TEST_F(DecisionInputsServiceTest, SafetyCriticalAnswersKeepTheirGridAndTheToolWritesItBack) {
  const double t0 =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - 60;
  const std::string walk = Predict("worker-1", t0, "I'm walking forward", Mode::kLevelGround);
  const std::string ladder =
      Predict("worker-1", t0 + 2, "climbing down the ladder", Mode::kConstructionLadderDown);
  const std::string ladder_grid = last_grid_;
  ASSERT_FALSE(ladder.empty());

  const std::string out = server_->dir() + "/inputs-ladder";
  CliRun kept = Cli({"inputs", ladder, "--out", out});
  ASSERT_EQ(kept.code, 0) << kept.out;
  std::ifstream in(out + "/grid.jpg", std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(bytes.str(), ladder_grid) << "the kept grid is not the one sent";
  EXPECT_NE(kept.out.find(Sha256Hex(ladder_grid)), std::string::npos) << kept.out;

  // A routine answer keeps only the hashes.
  CliRun routine = Cli({"inputs", walk, "--out", server_->dir() + "/inputs-walk"});
  EXPECT_EQ(routine.code, 1) << routine.out;
  EXPECT_NE(routine.out.find("no inputs kept"), std::string::npos) << routine.out;

  // Kept bytes edited behind the service's back no longer match their record.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE decision_inputs SET grid = X'FFD8FF00'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  CliRun altered = Cli({"inputs", ladder, "--out", out});
  EXPECT_EQ(altered.code, 3) << altered.out;
  EXPECT_NE(altered.out.find("ALTERED"), std::string::npos) << altered.out;

  // A 30-day retention and no size cap: nothing to prune yet.
  CliRun prune = Cli({"prune-inputs", "--retention-days", "30", "--max-mb", "0"});
  EXPECT_EQ(prune.code, 0) << prune.out;
  EXPECT_NE(prune.out.find("pruned 0 past the retention and 0 beyond the size cap"), std::string::npos)
      << prune.out;
  EXPECT_NE(prune.out.find("1 kept"), std::string::npos) << prune.out;
}

}  // namespace
}  // namespace locomem::testing
