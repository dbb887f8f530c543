// The LTM store over a real PostgreSQL 15 (support/postgres_server.h): two
// stores on one database, acknowledged writes surviving a killed client and
// a server restart, versioned migrations, parameterised statements, models,
// an unreachable server.
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "locomem/memory/ltm_store.h"
#include "locomem/memory/postgres_records.h"
#include "support/installed.h"
#include "support/postgres_server.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using locomem::testing::PostgresTest;
using testing::Axis;
using testing::MakeEvent;
using testing::QueryAlong;
using testing::TempDir;

class LtmPostgresTest : public PostgresTest {
 protected:
  static LtmConfig Config(const std::string& dsn) {
    LtmConfig c;
    c.store = StoreKind::kPostgres;
    c.postgres.dsn = dsn;
    return c;
  }
  static Result<std::unique_ptr<LtmStore>> Open(const std::string& dsn) {
    return LtmStore::Open("", Config(dsn));
  }

  /// The first column of the first row of `sql` as text ("" when no row).
  static std::string Scalar(const std::string& dsn, const std::string& sql) {
    PGconn* conn = PQconnectdb(dsn.c_str());
    PGresult* res = PQexec(conn, sql.c_str());
    std::string out = PQntuples(res) > 0 ? PQgetvalue(res, 0, 0) : "";
    PQclear(res);
    PQfinish(conn);
    return out;
  }
};

TEST_F(LtmPostgresTest, AStoreOpenedLaterSeesTheEventsOfAnother) {
  const std::string dsn = FreshDatabase();
  auto a = Open(dsn);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b_early = Open(dsn);  // open before A writes: knows nothing of A's events
  ASSERT_TRUE(b_early.ok()) << b_early.status().ToString();
  LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 1), Mode::kStairDescension, 7.0);
  e.id = "from-a";
  e.frame_set = std::vector<float>(9 * 4, 0.5F);  // nine unit frames
  auto added = (*a)->Add(e);
  ASSERT_TRUE(added.ok()) << added.status().ToString();
  ASSERT_TRUE((*a)->Label("from-a", Mode::kSittingDown).ok());

  auto b = Open(dsn);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  auto got = (*b)->Get("from-a");
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->text_embedding, Axis(4, 0));
  EXPECT_EQ(got->image_embedding, Axis(4, 1));
  EXPECT_EQ(got->frame_set, e.frame_set);
  EXPECT_EQ(got->confirmed_mode, Mode::kSittingDown);
  EXPECT_DOUBLE_EQ(got->timestamp, 7.0);
  auto hits = (*b)->Query(QueryAlong("site", 4, 0));
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 1U);
  EXPECT_EQ((*hits)[0].event.id, "from-a");

  // Whether or not the early store has caught up yet, the id is taken and
  // the namespace's dimensions are fixed (the database enforces both).
  EXPECT_EQ((*b_early)->Add(e).status().code(), StatusCode::kAlreadyExists);
  auto other_dims = (*b_early)->Add(MakeEvent("site", Axis(8, 0), Axis(8, 1)));
  EXPECT_EQ(other_dims.status().code(), StatusCode::kInvalidArgument) << other_dims.status().ToString();
}

TEST_F(LtmPostgresTest, AStoreFollowsTheWritesOfAnother) {
  const std::string dsn = FreshDatabase();
  auto a = Open(dsn);
  auto b = Open(dsn);
  ASSERT_TRUE(a.ok() && b.ok());
  auto sees = [&](const std::string& id) { return (*b)->Get(id).ok(); };
  LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 1), Mode::kLevelGround, 3.0);
  e.id = "a-1";
  ASSERT_TRUE((*a)->Add(e).ok());
  ASSERT_TRUE(locomem::testing::WaitUntil([&] { return sees("a-1"); }, std::chrono::seconds(30)));
  auto hits = (*b)->Query(QueryAlong("site", 4, 0));
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 1U);
  EXPECT_EQ((*hits)[0].event.id, "a-1");

  // A label, a reinforcement and a deletion follow too.
  ASSERT_TRUE((*a)->Label("a-1", Mode::kStairDescension).ok());
  LtmQuery reinforce = QueryAlong("site", 4, 0);
  reinforce.reinforce = true;
  ASSERT_TRUE((*a)->Query(reinforce).ok());
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        auto got = (*b)->Query(QueryAlong("site", 4, 0));
        return got.ok() && got->size() == 1 && (*got)[0].event.confirmed_mode == Mode::kStairDescension &&
               (*got)[0].event.access_count == 1;
      },
      std::chrono::seconds(30)));
  ASSERT_TRUE((*a)->Delete("a-1").ok());
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        auto got = (*b)->Query(QueryAlong("site", 4, 0));
        return got.ok() && got->empty();
      },
      std::chrono::seconds(30)));
  EXPECT_EQ((*b)->Get("a-1").status().code(), StatusCode::kNotFound);

  // B's own writes reach A, and neither indexes an event twice.
  ASSERT_TRUE(
      (*b)->AddBatch({MakeEvent("site", Axis(4, 2), Axis(4, 2)), MakeEvent("site", Axis(4, 3), Axis(4, 3))})
          .ok());
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] { return (*a)->Stats("site").ok() && (*a)->Stats("site")->at(0).events == 2; },
      std::chrono::seconds(30)));
  ASSERT_TRUE((*b)->CatchUp().ok());
  EXPECT_EQ((*b)->Stats("site")->at(0).events, 2);
  EXPECT_EQ((*a)->applied_sequence(), (*b)->applied_sequence());
}

TEST_F(LtmPostgresTest, AFollowerCatchesUpAfterTheServerRestarts) {
  const std::string dsn = FreshDatabase();
  auto a = Open(dsn);
  auto b = Open(dsn);
  ASSERT_TRUE(a.ok() && b.ok());
  std::string error;
  ASSERT_TRUE(server().Restart(&error)) << error;
  // A's connection is re-established by its next call; B's follower
  // reconnects and catches up by sequence, whatever notifications it missed.
  std::vector<std::string> ids;
  for (int i = 0; i < 20; ++i) {
    LtmEvent e = MakeEvent("site", Axis(4, i % 4), Axis(4, 0));
    e.id = "after-restart-" + std::to_string(i);
    auto added = (*a)->Add(e);
    if (!added.ok()) {
      // The first call after the restart may see the old connection die.
      EXPECT_EQ(added.status().code(), StatusCode::kUnavailable) << added.status().ToString();
      added = (*a)->Add(e);
    }
    ASSERT_TRUE(added.ok()) << added.status().ToString();
    ids.push_back(*added);
  }
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        for (const auto& id : ids)
          if (!(*b)->Get(id).ok()) return false;
        return true;
      },
      std::chrono::seconds(60)));
  EXPECT_EQ((*b)->Stats("site")->at(0).events, 20);
}

TEST_F(LtmPostgresTest, AcknowledgedWritesSurviveKillingTheClientAndRestartingTheServer) {
  const std::string dsn = FreshDatabase();
  TempDir dir;
  const std::string acked = dir.File("acked.txt");
  auto options = locomem::testing::ChildProcess::Options::Command(
      locomem::testing::BinaryPath("tests/memory/ltm_pg_writer"), {dsn}, dir.File("writer.log"));
  options.stdout_file = acked;
  auto writer = locomem::testing::ChildProcess::Start(options);
  ASSERT_NE(writer, nullptr);
  auto lines = [&] {
    std::ifstream in(acked);
    std::vector<std::string> out;
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    for (std::size_t nl = all.find('\n'); nl != std::string::npos; nl = all.find('\n', start)) {
      out.push_back(all.substr(start, nl - start));  // complete lines only
      start = nl + 1;
    }
    return out;
  };
  ASSERT_TRUE(locomem::testing::WaitUntil([&] { return lines().size() >= 200; }, std::chrono::seconds(120)))
      << writer->Log();
  writer->Kill();  // SIGKILL, mid-write
  const auto ids = lines();

  std::string error;
  ASSERT_TRUE(server().Restart(&error)) << error;
  auto store = Open(dsn);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  for (const auto& id : ids) EXPECT_TRUE((*store)->Get(id).ok()) << "acknowledged event " << id << " lost";
  auto stats = (*store)->Stats("kill");
  ASSERT_TRUE(stats.ok());
  EXPECT_GE((*stats)[0].events, static_cast<std::int64_t>(ids.size()));
}

TEST_F(LtmPostgresTest, MigrationFromEmptyAndReopenAreIdempotent) {
  const std::string dsn = FreshDatabase();
  for (int i = 0; i < 3; ++i) {
    auto store = Open(dsn);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    if (i == 0) {
      ASSERT_TRUE((*store)->Add(MakeEvent("n", Axis(4, 0), Axis(4, 1))).ok());
    }
  }
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM schema_migrations"), std::to_string(kPostgresSchemaVersion));
  EXPECT_EQ(Scalar(dsn, "SELECT max(version) FROM schema_migrations"),
            std::to_string(kPostgresSchemaVersion));
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_events"), "1");

  // Two stores opening a fresh database at once migrate it once.
  const std::string racing = FreshDatabase();
  std::vector<std::thread> openers;
  std::vector<Status> outcomes(4);
  for (int i = 0; i < 4; ++i) {
    openers.emplace_back([&, i] { outcomes[i] = Open(racing).status(); });
  }
  for (auto& t : openers) t.join();
  for (const auto& s : outcomes) EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(Scalar(racing, "SELECT count(*) FROM schema_migrations"), std::to_string(kPostgresSchemaVersion));

  // A newer schema than this build knows is refused, naming both versions.
  std::string error;
  ASSERT_TRUE(locomem::testing::PostgresServer::Execute(
      dsn, "INSERT INTO schema_migrations(version, description) VALUES (99, 'future')", &error))
      << error;
  auto newer = Open(dsn);
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(newer.status().message().find("schema version 99"), std::string::npos)
      << newer.status().message();

  // LTM tables without a migration record are not ours.
  const std::string foreign = FreshDatabase();
  ASSERT_TRUE(
      locomem::testing::PostgresServer::Execute(foreign, "CREATE TABLE ltm_events (x integer)", &error))
      << error;
  auto refused = Open(foreign);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition) << refused.status().ToString();
}

TEST_F(LtmPostgresTest, ValuesWithQuotesAndSqlAreStoredVerbatim) {
  const std::string dsn = FreshDatabase();
  const std::string id = "x'); DROP TABLE ltm_events; --";
  const std::string ns = "site\"'; DELETE FROM ltm_namespaces; --";
  const std::string command = "it's \"quoted\" \\ back\\slash $1 $$ 'stair' ; -- comment";
  {
    auto store = Open(dsn);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    LtmEvent e = MakeEvent(ns, Axis(4, 0), Axis(4, 1));
    e.id = id;
    e.command = command;
    e.summary = "Stufe – Leiter ✓";
    e.session_id = "s'1";
    ASSERT_TRUE((*store)->Add(e).ok());
    ASSERT_TRUE((*store)->Label(id, Mode::kLowSpace).ok());
  }
  auto store = Open(dsn);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto got = (*store)->Get(id);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->id, id);
  EXPECT_EQ(got->ns, ns);
  EXPECT_EQ(got->command, command);
  EXPECT_EQ(got->summary, "Stufe – Leiter ✓");
  EXPECT_EQ(got->session_id, "s'1");
  EXPECT_EQ((*store)->Namespaces(), std::vector<std::string>{ns});
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_events"), "1");
  ASSERT_TRUE((*store)->Delete(id).ok());
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_events"), "0");
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_namespaces"), "1");
}

TEST_F(LtmPostgresTest, ModelsAreVersionedAcrossStores) {
  const std::string dsn = FreshDatabase();
  auto a = Open(dsn);
  auto b = Open(dsn);
  ASSERT_TRUE(a.ok() && b.ok());
  StoredModel m;
  m.ns = "site'a";
  m.kind = ModelKind::kFusion;
  m.body = std::string("{\"w\":[1]}\0binary", 15);
  m.description = "first";
  EXPECT_EQ((*a)->GetModel("site'a", ModelKind::kFusion).status().code(), StatusCode::kNotFound);
  std::vector<std::thread> writers;
  std::vector<std::int64_t> versions(8, 0);
  for (int i = 0; i < 8; ++i) {
    writers.emplace_back([&, i] {
      auto put = (i % 2 == 0 ? *a : *b)->PutModel(m);
      if (put.ok()) versions[i] = put->version;
    });
  }
  for (auto& t : writers) t.join();
  EXPECT_EQ(std::set<std::int64_t>(versions.begin(), versions.end()),
            (std::set<std::int64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  auto c = Open(dsn);
  ASSERT_TRUE(c.ok());
  auto newest = (*c)->GetModel("site'a", ModelKind::kFusion);
  ASSERT_TRUE(newest.ok()) << newest.status().ToString();
  EXPECT_EQ(newest->version, 8);
  EXPECT_EQ(newest->body, m.body);
  EXPECT_EQ(newest->id, ModelId(ModelKind::kFusion, 8, m.body));
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_models"), "8");
}

TEST_F(LtmPostgresTest, MaintenanceRunsOncePerNamespaceWhateverTheReplicas) {
  const std::string dsn = FreshDatabase();
  auto a = Open(dsn);
  auto b = Open(dsn);
  ASSERT_TRUE(a.ok() && b.ok());
  constexpr double kDay = 86400.0;
  for (const std::string ns : {"site", "yard"}) {
    LtmEvent old_event = MakeEvent(ns, Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 0.0);
    old_event.id = ns + "-old";
    LtmEvent new_event = MakeEvent(ns, Axis(4, 1), Axis(4, 1), Mode::kLevelGround, 10 * kDay);
    new_event.id = ns + "-new";
    ASSERT_TRUE((*a)->AddBatch({old_event, new_event}).ok());
  }
  ASSERT_TRUE(
      locomem::testing::WaitUntil([&] { return (*b)->Namespaces().size() == 2; }, std::chrono::seconds(30)));

  // Another session holds yard's maintenance lock: A maintains site only.
  PGconn* holder = PQconnectdb(dsn.c_str());
  PQclear(PQexec(holder, "SELECT pg_advisory_lock(27757, hashtext('yard'))"));  // 27757 = 0x6c6d
  auto first = (*a)->MaintainDue(3600);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->ran, std::vector<std::string>{"site"});
  EXPECT_EQ(first->skipped, std::vector<std::string>{"yard"});
  EXPECT_EQ(first->report.decayed, 1);  // site-old, 10 days older than the newest
  PQfinish(holder);                     // its lock goes with its session

  // B finds site done within the interval and takes yard.
  auto second = (*b)->MaintainDue(3600);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(second->ran, std::vector<std::string>{"yard"});
  EXPECT_EQ(second->skipped, std::vector<std::string>{"site"});
  // Neither is due again for either replica; each learns the other's outcome.
  auto third = (*a)->MaintainDue(3600);
  ASSERT_TRUE(third.ok());
  EXPECT_TRUE(third->ran.empty());
  for (auto* store : {&*a, &*b}) {
    ASSERT_TRUE(locomem::testing::WaitUntil(
        [&] {
          auto site = (*store)->Get("site-old");
          auto yard = (*store)->Get("yard-old");
          return site.ok() && yard.ok() && site->importance < 0.7 && yard->importance < 0.7;
        },
        std::chrono::seconds(30)));
  }
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_maintenance"), "2");
}

/// A self-signed certificate for localhost / 127.0.0.1 (openssl CLI) in `dir`.
bool SelfSigned(const std::string& dir, const std::string& name) {
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=localhost"
      " -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
      dir + "/" + name + ".key -out " + dir + "/" + name + ".crt >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

TEST(LtmPostgresTls, TheStoreConnectsOverVerifiedTlsWithAPasswordFileAndOnlySo) {
  LOCOMEM_REQUIRE_INSTALLED(locomem::testing::PostgresServer::MissingReason().empty(),
                            locomem::testing::PostgresServer::MissingReason());
  TempDir dir;
  const std::string where = std::filesystem::path(dir.File("x")).parent_path().string();
  ASSERT_TRUE(SelfSigned(where, "server") && SelfSigned(where, "rogue")) << "openssl failed";
  auto config = [](const std::string& dsn) {
    LtmConfig c;
    c.store = StoreKind::kPostgres;
    c.postgres.dsn = dsn;
    c.postgres.connect_timeout_seconds = 5;
    return c;
  };
  std::string error;
  auto server = locomem::testing::PostgresServer::Start(&error);
  ASSERT_NE(server, nullptr) << error;
  ASSERT_TRUE(server->EnableTls(dir.File("server.crt"), dir.File("server.key"), "site", "s3cret-pw",
                                "ltm_tls", &error))
      << error << server->Log();
  const std::string passfile = dir.File("pgpass");
  std::ofstream(passfile) << "localhost:" << server->port() << ":ltm_tls:site:s3cret-pw\n";
  ASSERT_EQ(::chmod(passfile.c_str(), 0600), 0);  // libpq ignores a readable password file
  const std::string base = server->DsnFor("localhost", "site", "ltm_tls");
  const std::string verified =
      base + " sslmode=verify-full sslrootcert=" + dir.File("server.crt") + " passfile=" + passfile;

  auto store = LtmStore::Open("", config(verified));
  ASSERT_TRUE(store.ok()) << store.status().ToString() << "\n" << server->Log();
  LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 1), Mode::kLevelGround, 1.0);
  e.id = "over-tls";
  ASSERT_TRUE((*store)->Add(e).ok());
  EXPECT_TRUE((*store)->Get("over-tls").ok());
  PGconn* conn = PQconnectdb(verified.c_str());
  EXPECT_EQ(PQstatus(conn), CONNECTION_OK) << PQerrorMessage(conn);
  EXPECT_EQ(PQsslInUse(conn), 1);
  PQfinish(conn);

  // Without TLS, with a certificate from another CA, or with a wrong password: refused.
  const std::vector<std::string> refused{
      base + " sslmode=disable passfile=" + passfile,
      base + " sslmode=verify-full sslrootcert=" + dir.File("rogue.crt") + " passfile=" + passfile,
      base + " sslmode=verify-full sslrootcert=" + dir.File("server.crt") + " password=wrong-pw"};
  for (const std::string& dsn : refused) {
    auto r = LtmStore::Open("", config(dsn));
    ASSERT_FALSE(r.ok()) << dsn;
    EXPECT_EQ(r.status().code(), StatusCode::kUnavailable) << r.status().ToString();
    EXPECT_EQ(r.status().message().find("wrong-pw"), std::string::npos) << "the password leaked";
  }
}

TEST_F(LtmPostgresTest, AnUnreachableServerIsUnavailableAndThePasswordIsNotShown) {
  LtmConfig c = Config("host=127.0.0.1 port=1 dbname=x user=u password=s3cret connect_timeout=2");
  auto store = LtmStore::Open("", c);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kUnavailable) << store.status().ToString();
  EXPECT_EQ(store.status().message().find("s3cret"), std::string::npos) << store.status().message();
  EXPECT_EQ(RedactDsn("postgresql://loco:pw@db:5432/ltm?sslmode=verify-full"),
            "postgresql://loco:***@db:5432/ltm?sslmode=verify-full");
  EXPECT_EQ(RedactDsn("host=db password='a b' user=x"), "host=db password=*** user=x");
}

}  // namespace
}  // namespace locomem::memory
