// `locomem decisions replay` end to end: the real locomem-prediction keeps
// every answer's inputs and replay context in its database; the real tool
// runs them again under the configuration the records name (stored by the
// service) and finds the same answers, shows what a what-if configuration
// changes, and refuses kept bytes altered behind the service's back.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "decisions_fixture.h"
#include "support/sqlite_edit.h"

namespace locomem::testing {
namespace {

class DecisionReplayTest : public DecisionsServiceTest {
 protected:
  void SetUp() override { StartServer("  keep_inputs: all\n"); }

  /// One worker's session: clear commands, a vague one and one the frames
  /// contradict, so that refinement and the guard have work to do.
  std::vector<std::string> PredictSession() {
    const double t0 =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - 60;
    std::vector<std::string> ids;
    ids.push_back(Predict("worker-1", t0, "I'm walking forward", Mode::kLevelGround));
    ids.push_back(Predict("worker-1", t0 + 2, "climbing down the ladder", Mode::kConstructionLadderDown));
    ids.push_back(Predict("worker-1", t0 + 4, "okay", Mode::kConstructionLadderDown));
    ids.push_back(Predict("worker-1", t0 + 6, "going up the stairs", Mode::kStairAscension));
    ids.push_back(Predict("worker-1", t0 + 8, "I'm walking forward", Mode::kStairAscension));
    ids.push_back(Predict("worker-2", t0 + 9, "hmm", Mode::kLevelGround));
    ids.push_back(Predict("worker-2", t0 + 11, "now down the stairs", Mode::kStairDescension));
    return ids;
  }
};

TEST_F(DecisionReplayTest, EveryKeptAnswerReplaysToTheSameAnswerUnderTheConfigItNames) {
  const std::vector<std::string> ids = PredictSession();
  for (const auto& id : ids) ASSERT_FALSE(id.empty());

  CliRun all = Cli({"replay"});
  EXPECT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find(std::to_string(ids.size()) + " replayed: " + std::to_string(ids.size()) +
                         " the same, 0 different"),
            std::string::npos)
      << all.out;
  EXPECT_EQ(all.out.find("DIFFERS"), std::string::npos) << all.out;

  // The session's records include a refined answer (its LTM retrieval is
  // replayed from the context), so the test covers that path.
  CliRun exported = Cli({"export", "--format", "jsonl"});
  ASSERT_EQ(exported.code, 0) << exported.out;
  EXPECT_NE(exported.out.find("\"refined\":true"), std::string::npos) << exported.out;
  EXPECT_NE(exported.out.find("\"memory_sha256\""), std::string::npos) << exported.out;

  CliRun one = Cli({"replay", ids[2]});
  EXPECT_EQ(one.code, 0) << one.out;
  EXPECT_EQ(one.out.rfind("SAME " + ids[2], 0), 0u) << one.out;

  CliRun session = Cli({"replay", "--session", "worker-2"});
  EXPECT_EQ(session.code, 0) << session.out;
  EXPECT_NE(session.out.find("2 replayed: 2 the same"), std::string::npos) << session.out;
}

TEST_F(DecisionReplayTest, AWhatIfConfigShowsWhatWouldChange) {
  const std::vector<std::string> ids = PredictSession();
  const std::string what_if = server_->dir() + "/what-if.yaml";
  // The frames unseen: every frame source and the fused answer move.
  std::ofstream(what_if) << "agent:\n  local:\n    use_visual: false\n";
  CliRun run = Cli({"replay", "--config", what_if});
  EXPECT_EQ(run.code, 4) << run.out;
  EXPECT_NE(run.out.find("DIFFERS"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("evidence frame_cues"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("different"), std::string::npos) << run.out;

  std::ofstream(what_if) << "agent:\n  no_such_key: 1\n";
  CliRun bad = Cli({"replay", ids[0], "--config", what_if});
  EXPECT_EQ(bad.code, 4) << bad.out;
  EXPECT_NE(bad.out.find("no_such_key"), std::string::npos) << bad.out;
}

TEST_F(DecisionReplayTest, KeptBytesAlteredBehindTheServiceAreNotReplayed) {
  const std::vector<std::string> ids = PredictSession();
  memory::testing::ExecSql(
      db_, "UPDATE decision_inputs SET context = CAST('{\"version\":1}' AS BLOB) WHERE event_id = '" +
               ids[1] + "'");
  memory::testing::ExecSql(db_, "UPDATE decision_inputs SET context = X'' WHERE event_id = '" + ids[3] + "'");
  CliRun altered = Cli({"replay", ids[1]});
  EXPECT_EQ(altered.code, 4) << altered.out;
  EXPECT_NE(altered.out.find("NOT REPLAYED " + ids[1]), std::string::npos) << altered.out;
  EXPECT_NE(altered.out.find("DATA_LOSS"), std::string::npos) << altered.out;
  EXPECT_NE(altered.out.find("replay context"), std::string::npos) << altered.out;

  CliRun all = Cli({"replay"});
  EXPECT_EQ(all.code, 4) << all.out;
  EXPECT_NE(all.out.find(std::to_string(ids.size() - 2) + " replayed: " + std::to_string(ids.size() - 2) +
                         " the same, 0 different; 2 not replayed"),
            std::string::npos)
      << all.out;

  CliRun missing = Cli({"replay", "no-such-event"});
  EXPECT_EQ(missing.code, 1) << missing.out;
  EXPECT_NE(missing.out.find("NOT_FOUND"), std::string::npos) << missing.out;
}

TEST_F(DecisionsServiceTest, AnswersWithoutKeptInputsAreCountedNotReplayed) {
  const double t0 =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - 60;
  ASSERT_FALSE(Predict("worker-1", t0, "I'm walking forward", Mode::kLevelGround).empty());
  CliRun all = Cli({"replay"});
  EXPECT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find("0 replayed: 0 the same, 0 different; 0 not replayed; 1 without kept inputs"),
            std::string::npos)
      << all.out;
}

}  // namespace
}  // namespace locomem::testing
