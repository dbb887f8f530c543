// `locomem memory migrate --from sqlite:PATH --to postgres:DSN` end to end:
// the real CLI binary, a real SQLite file and a real PostgreSQL. The copy
// answers queries like the original, a second run copies nothing, a target
// that differs fails the verification.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "locomem/memory/ltm_store.h"
#include "support/postgres_server.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;
using testing::Axis;
using testing::MakeEvent;
using testing::TempDir;
using testing::Tilted;

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class MemoryMigrateCli : public locomem::testing::PostgresTest {
 protected:
  CliRun Run(const std::vector<std::string>& args) {
    const std::string base = dir_.File("cli-" + std::to_string(runs_++));
    auto o = ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"), args, base + ".err");
    o.stdout_file = base + ".out";
    auto child = ChildProcess::Start(o);
    CliRun r;
    if (child == nullptr) return r;
    r.code = child->Wait(std::chrono::seconds(120)).value_or(-1);
    r.out = ReadFile(base + ".out");
    r.err = ReadFile(base + ".err");
    return r;
  }
  static LtmConfig Postgres(const std::string& dsn) {
    LtmConfig c;
    c.store = StoreKind::kPostgres;
    c.postgres.dsn = dsn;
    return c;
  }
  static LtmQuery Along(const std::string& ns, int axis) {
    LtmQuery q;
    q.ns = ns;
    q.text_embedding = Axis(4, axis);
    q.image_embedding = Axis(4, axis);
    q.discrepancy = 0.3;
    q.reinforce = false;
    q.as_of = 100.0;
    return q;
  }

  TempDir dir_;
  int runs_ = 0;
};

TEST_F(MemoryMigrateCli, CopiesASiteIdempotentlyAndTheCopyAnswersAlike) {
  const std::string db = dir_.File("site.db");
  {
    auto store = LtmStore::Open(db);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    std::vector<LtmEvent> events;
    for (int i = 0; i < 6; ++i) {
      LtmEvent e =
          MakeEvent(i < 4 ? "site-a" : "site-b'x", Tilted(4, 0, 1, 0.2 * i), Tilted(4, 1, 2, 0.1 * i),
                    i % 2 == 0 ? Mode::kLevelGround : Mode::kStairDescension, 10.0 + i);
      e.id = "ev-" + std::to_string(i) + (i == 5 ? "'; DROP TABLE ltm_events; --" : "");
      if (i == 1) e.frame_set = std::vector<float>(9 * 4, 0.5F);
      events.push_back(std::move(e));
    }
    ASSERT_TRUE((*store)->AddBatch(events).ok());
    ASSERT_TRUE((*store)->Label("ev-2", Mode::kLowSpace).ok());
    LtmQuery reinforce = Along("site-a", 0);
    reinforce.reinforce = true;
    for (int i = 0; i < 17; ++i) ASSERT_TRUE((*store)->Query(reinforce).ok());  // boosted past the 15th
    ASSERT_TRUE((*store)->Maintain(50 * 86400.0, "site-a").ok());
    StoredModel m;
    m.ns = "site-a";
    m.kind = ModelKind::kFusion;
    m.body = R"({"w":[1]})";
    ASSERT_TRUE((*store)->PutModel(m).ok());
    m.body = R"({"w":[2]})";
    ASSERT_TRUE((*store)->PutModel(m).ok());
  }
  const std::string dsn = FreshDatabase();
  const std::vector<std::string> args{"memory", "migrate",         "--from",  "sqlite:" + db,
                                      "--to",   "postgres:" + dsn, "--batch", "4"};
  CliRun first = Run(args);
  ASSERT_EQ(first.code, 0) << first.out << first.err;
  EXPECT_NE(first.out.find("events: 4 / 6"), std::string::npos) << first.out;  // progress per batch
  EXPECT_NE(first.out.find("events copied 6, already present 0; models copied 2, already present 0"),
            std::string::npos)
      << first.out;
  EXPECT_NE(first.out.find("verified"), std::string::npos) << first.out;

  CliRun again = Run(args);
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("events copied 0, already present 6; models copied 0, already present 2"),
            std::string::npos)
      << again.out;

  // Same events, same query results, same models.
  auto sqlite = LtmStore::Open(db);
  auto pg = LtmStore::Open("", Postgres(dsn));
  ASSERT_TRUE(sqlite.ok() && pg.ok()) << pg.status().ToString();
  EXPECT_EQ((*sqlite)->Namespaces(), (*pg)->Namespaces());
  for (const auto& ns : (*sqlite)->Namespaces()) {
    for (int axis = 0; axis < 3; ++axis) {
      auto a = (*sqlite)->Query(Along(ns, axis));
      auto b = (*pg)->Query(Along(ns, axis));
      ASSERT_TRUE(a.ok() && b.ok());
      ASSERT_EQ(a->size(), b->size());
      for (std::size_t i = 0; i < a->size(); ++i) {
        EXPECT_EQ((*a)[i].event.id, (*b)[i].event.id);
        EXPECT_DOUBLE_EQ((*a)[i].composite, (*b)[i].composite);
        EXPECT_EQ((*a)[i].event.access_count, (*b)[i].event.access_count);
      }
    }
  }
  auto labelled = (*pg)->Get("ev-2");
  ASSERT_TRUE(labelled.ok());
  EXPECT_EQ(labelled->confirmed_mode, Mode::kLowSpace);
  EXPECT_EQ((*pg)->Get("ev-1")->frame_set, std::vector<float>(9 * 4, 0.5F));
  EXPECT_EQ((*pg)->GetModel("site-a", ModelKind::kFusion)->version, 2);
  EXPECT_EQ((*pg)->GetModel("site-a", ModelKind::kFusion)->body, R"({"w":[2]})");

  // A target holding something else fails the verification.
  ASSERT_TRUE((*pg)->Add(MakeEvent("site-a", Axis(4, 3), Axis(4, 3))).ok());
  pg->reset();
  sqlite->reset();
  CliRun differs = Run(args);
  EXPECT_EQ(differs.code, 1) << differs.out << differs.err;
  EXPECT_NE(differs.out.find("namespace site-a: source 4 events"), std::string::npos) << differs.out;
  EXPECT_NE(differs.out.find("DIFFERENT"), std::string::npos) << differs.out;
  EXPECT_NE(differs.err.find("verification failed"), std::string::npos) << differs.err;
}

TEST_F(MemoryMigrateCli, HelpExplainsItAndBadStoresAreRefused) {
  CliRun help = Run({"memory", "migrate", "--help"});
  EXPECT_EQ(help.code, 0) << help.err;
  for (const char* words :
       {"sqlite:PATH", "postgres:DSN", "LOCOMEM_PG_DSN", "copies nothing new", "SHA-256"}) {
    EXPECT_NE(help.out.find(words), std::string::npos) << words << "\n" << help.out;
  }
  CliRun missing =
      Run({"memory", "migrate", "--from", "sqlite:" + dir_.File("none.db"), "--to", "postgres:x"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("NOT_FOUND"), std::string::npos) << missing.err;
  CliRun bad = Run({"memory", "migrate", "--from", "mysql:x", "--to", "postgres:x"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("is not sqlite:PATH or postgres:DSN"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace locomem::memory
