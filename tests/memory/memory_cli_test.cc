// `locomem memory` reads where the memory is (--db PATH or --target
// HOST:PORT, with --timeout and the link flags) one way for every subcommand:
// as the group's options, before or after the subcommand. Checked through the
// real binaries: locomem-synth writes a labelled walk, `locomem memory import`
// stores it into a database file and into a real locomem-memory, and `stats`
// reads the same file or service back.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "memory_server.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;
using locomem::testing::ChildRun;
using locomem::testing::RunToExit;

class MemoryCli : public ::testing::Test {
 protected:
  ChildRun Locomem(const std::vector<std::string>& args) {
    return RunToExit(ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"), args),
                     dir_.File("cli-" + std::to_string(runs_++)), std::chrono::seconds(120));
  }

  // A labelled walk of `events` events (data.json + images/) in dir_/walk.
  std::string Walk(int events) {
    const std::string walk = dir_.File("walk");
    const ChildRun synth = RunToExit(
        ChildProcess::Options::Command(BinaryPath("synth/locomem-synth"),
                                       {"--out", walk, "--events", std::to_string(events), "--seed", "3"}),
        dir_.File("synth"), std::chrono::seconds(120));
    EXPECT_EQ(synth.code, 0) << synth.err;
    return walk;
  }

  // The `events` column of `stats` for namespace `ns`; -1 when it is not listed.
  static long long EventsOf(const std::string& stats, const std::string& ns) {
    std::istringstream in(stats);
    for (std::string line; std::getline(in, line);) {
      std::istringstream cols(line);
      std::string name;
      long long events = -1;
      if (cols >> name >> events && name == ns) return events;
    }
    return -1;
  }

  TempDir dir_;
  int runs_ = 0;
};

TEST_F(MemoryCli, ImportReadsTheGroupDbBeforeOrAfterTheSubcommand) {
  const std::string walk = Walk(4);
  const std::string db = dir_.File("site.db");
  const ChildRun before =
      Locomem({"memory", "--db", db, "import", "--data", walk, "--no-fit", "--namespace", "a"});
  ASSERT_EQ(before.code, 0) << before.out << before.err;
  EXPECT_NE(before.out.find("imported 4 labelled events"), std::string::npos) << before.out;
  const ChildRun after =
      Locomem({"memory", "import", "--data", walk, "--no-fit", "--namespace", "b", "--db", db});
  ASSERT_EQ(after.code, 0) << after.out << after.err;

  // stats reads the same file whichever side of the subcommand --db is on.
  for (const auto& args : {std::vector<std::string>{"memory", "--db", db, "stats"},
                           std::vector<std::string>{"memory", "stats", "--db", db}}) {
    const ChildRun stats = Locomem(args);
    ASSERT_EQ(stats.code, 0) << stats.err;
    EXPECT_EQ(EventsOf(stats.out, "a"), 4) << stats.out;
    EXPECT_EQ(EventsOf(stats.out, "b"), 4) << stats.out;
  }

  // Neither or both of --db and --target: the same refusal as for stats, before any work.
  for (const auto& args : {std::vector<std::string>{"memory", "import", "--data", walk, "--no-fit"},
                           std::vector<std::string>{"memory", "--db", db, "--target", "127.0.0.1:1", "import",
                                                    "--data", walk}}) {
    const ChildRun refused = Locomem(args);
    EXPECT_EQ(refused.code, 2) << refused.err;
    EXPECT_NE(refused.err.find("give exactly one of --target HOST:PORT (memory service) or --db PATH"),
              std::string::npos)
        << refused.err;
  }
}

TEST_F(MemoryCli, ImportReadsTheGroupTargetAsStatsDoes) {
  const std::string walk = Walk(4);
  MemoryServer::Options o;
  o.db = dir_.File("memory.db");
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;

  const ChildRun before = Locomem(
      {"memory", "--target", server->address(), "import", "--data", walk, "--no-fit", "--namespace", "a"});
  ASSERT_EQ(before.code, 0) << before.out << before.err;
  EXPECT_NE(before.out.find("imported 4 labelled events"), std::string::npos) << before.out;
  const ChildRun after = Locomem({"memory", "import", "--data", walk, "--no-fit", "--namespace", "b",
                                  "--target", server->address(), "--timeout", "20"});
  ASSERT_EQ(after.code, 0) << after.out << after.err;

  const ChildRun stats = Locomem({"memory", "--target", server->address(), "stats"});
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_EQ(EventsOf(stats.out, "a"), 4) << stats.out;
  EXPECT_EQ(EventsOf(stats.out, "b"), 4) << stats.out;

  // The service wrote them to its database file.
  ASSERT_TRUE(server->process().Terminate().has_value());
  const ChildRun file = Locomem({"memory", "--db", o.db, "stats"});
  ASSERT_EQ(file.code, 0) << file.err;
  EXPECT_EQ(EventsOf(file.out, "a"), 4) << file.out;
  EXPECT_EQ(EventsOf(file.out, "b"), 4) << file.out;

  // A service that is gone is reported before the import starts.
  const ChildRun gone = Locomem(
      {"memory", "--target", server->address(), "--timeout", "2", "import", "--data", walk, "--no-fit"});
  EXPECT_EQ(gone.code, 1) << gone.err;
  EXPECT_NE(gone.err.find("UNAVAILABLE"), std::string::npos) << gone.err;
}

}  // namespace
}  // namespace locomem::memory::testing
