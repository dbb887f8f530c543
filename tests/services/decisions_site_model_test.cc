// Replay under a site's fitted fusion model, end to end: `locomem memory
// import` fits and stores a model in the namespace's LTM, the real
// locomem-prediction answers STM+LTM events with it and records its id, and
// `locomem decisions replay` finds that model by id and gives every answer
// again, the same.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "decisions_fixture.h"
#include "support/sqlite_edit.h"

namespace locomem::testing {
namespace {

class DecisionSiteModelTest : public DecisionsServiceTest {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("locomem-decisions-site");
    const std::string walk = dir_ + "/walk";
    ASSERT_EQ(RunTool("synth/locomem-synth", {"--out", walk, "--events", "40", "--seed", "7"}, "synth"), 0);
    db_ = dir_ + "/site.db";
    ASSERT_EQ(RunTool("clients/cli/locomem", {"memory", "import", "--data", walk, "--db", db_}, "import"), 0);
    ASSERT_NE(log_.find("stored fusion model fusion-v1-"), std::string::npos) << log_;

    PredictionServer::Options o;
    o.env["LOCOMEM_API_TOKENS"] = std::string("gw-a:gateway:") + kGatewayToken;
    o.db = db_;
    const std::string config = dir_ + "/prediction.yaml";
    std::ofstream(config) << "decisions:\n  keep_inputs: all\n";
    o.extra_args = {"--config", config};
    server_ = PredictionServer::Start(o);
    ASSERT_NE(server_, nullptr);
  }

  /// Runs a built tool to completion; its stdout and stderr end up in log_.
  int RunTool(const std::string& binary, const std::vector<std::string>& args, const std::string& name) {
    ChildProcess::Options o;
    o.path = BinaryPath(binary);
    o.args = args;
    o.stdout_file = dir_ + "/" + name + ".out";
    o.log_file = dir_ + "/" + name + ".err";
    std::string err;
    auto child = ChildProcess::Start(o, &err);
    if (!child) {
      ADD_FAILURE() << err;
      return -1;
    }
    const int code = child->Wait(std::chrono::seconds(240)).value_or(-1);
    std::ifstream out(o.stdout_file);
    std::stringstream ss;
    ss << out.rdbuf();
    log_ = ss.str() + child->Log();
    EXPECT_EQ(code, 0) << binary << ": " << log_;
    return code;
  }

  std::string dir_;
  std::string log_;
};

TEST_F(DecisionSiteModelTest, AnswersGivenUnderTheSiteModelReplayTheSameUnderIt) {
  const double t0 =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - 60;
  std::vector<std::string> ids;
  const std::vector<std::pair<std::string, Mode>> commands = {
      {"I'm walking forward", Mode::kLevelGround},
      {"climbing down the ladder", Mode::kConstructionLadderDown},
      {"okay", Mode::kConstructionLadderDown},
      {"going up the stairs", Mode::kStairAscension},
      {"hmm", Mode::kStairAscension},
      {"now down the stairs", Mode::kStairDescension},
  };
  for (std::size_t i = 0; i < commands.size(); ++i) {
    ids.push_back(
        Predict("worker-1", t0 + 2.0 * static_cast<double>(i), commands[i].first, commands[i].second));
    ASSERT_FALSE(ids.back().empty());
  }

  // Every STM+LTM answer names the stored site model, not the cold default.
  CliRun exported = Cli({"export", "--format", "jsonl"});
  ASSERT_EQ(exported.code, 0) << exported.out;
  std::istringstream lines(exported.out);
  int site_model = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    EXPECT_NE(line.find("\"calibration_model_id\":\"fusion-v1-"), std::string::npos) << line;
    ++site_model;
  }
  EXPECT_EQ(site_model, static_cast<int>(ids.size()));

  CliRun replayed = Cli({"replay"});
  EXPECT_EQ(replayed.code, 0) << replayed.out;
  EXPECT_NE(replayed.out.find(std::to_string(ids.size()) + " replayed: " + std::to_string(ids.size()) +
                              " the same, 0 different"),
            std::string::npos)
      << replayed.out;
  EXPECT_EQ(replayed.out.find("DIFFERS"), std::string::npos) << replayed.out;

  // The replay did read the stored model: without it, the answers cannot be
  // replayed (the cold model is another model), and replay says why.
  memory::testing::ExecSql(db_, "DELETE FROM models");
  CliRun orphaned = Cli({"replay", ids[0]});
  EXPECT_NE(orphaned.code, 0) << orphaned.out;
  EXPECT_NE(orphaned.out.find("which is neither stored in namespace"), std::string::npos) << orphaned.out;
}

}  // namespace
}  // namespace locomem::testing
