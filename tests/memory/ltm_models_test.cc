// Fitted models in the LTM store (real SQLite files): versions per
// namespace and kind, the newest wins, every version kept, durable and
// upgraded into older files, and what is refused.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "locomem/memory/embedded_memory.h"
#include "locomem/memory/ltm_store.h"
#include "support/sqlite_edit.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::ExecSql;
using testing::MakeEvent;
using testing::TempDir;

constexpr char kBody1[] = R"({"weights":[0.5,0.25],"bias":-1})";  // SHA-256 6ca9fbd80414...
constexpr char kBody2[] = R"({"weights":[0.75]})";                // SHA-256 30acb34ad156...

StoredModel Model(const std::string& ns, const std::string& body, const std::string& description = "") {
  StoredModel m;
  m.ns = ns;
  m.kind = ModelKind::kFusion;
  m.body = body;
  m.description = description;
  return m;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// Runs `sql` on its own connection; returns the first column of the first row.
std::int64_t QueryInt(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::int64_t out = -1;
  if (sqlite3_step(stmt) == SQLITE_ROW) out = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

TEST(StoredModelNames, KindsAreNamedBothWays) {
  EXPECT_EQ(ModelKindName(ModelKind::kFusion), "fusion");
  EXPECT_EQ(ModelKindFromName("fusion"), ModelKind::kFusion);
  EXPECT_FALSE(ModelKindFromName("Fusion").has_value());
  EXPECT_FALSE(ModelKindFromName("").has_value());
  EXPECT_EQ(ModelId(ModelKind::kFusion, 7, kBody1), "fusion-v7-6ca9fbd80414");
}

TEST(LtmModels, PutAssignsVersionIdAndTimeAndGetReturnsIt) {
  TempDir dir;
  auto store = LtmStore::Open(dir.File("ltm.db"));
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  StoredModel in = Model("site-a", kBody1, "fitted on 113 labelled events");
  in.version = 42;  // ignored: the store assigns these
  in.id = "mine";
  in.created_at = 5.0;
  const double before = Now();
  auto put = (*store)->PutModel(in);
  const double after = Now();
  ASSERT_TRUE(put.ok()) << put.status().ToString();
  EXPECT_EQ(put->version, 1);
  EXPECT_EQ(put->id, "fusion-v1-6ca9fbd80414");
  EXPECT_GE(put->created_at, before);
  EXPECT_LE(put->created_at, after);
  EXPECT_EQ(put->body, kBody1);
  EXPECT_EQ(put->ns, "site-a");

  auto got = (*store)->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->ns, "site-a");
  EXPECT_EQ(got->kind, ModelKind::kFusion);
  EXPECT_EQ(got->version, 1);
  EXPECT_EQ(got->id, put->id);
  EXPECT_EQ(got->body, kBody1);
  EXPECT_EQ(got->description, "fitted on 113 labelled events");
  EXPECT_DOUBLE_EQ(got->created_at, put->created_at);
}

TEST(LtmModels, VersionsIncreasePerNamespaceTheNewestWinsAndOldOnesAreKept) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_EQ((*store)->PutModel(Model("site-a", kBody1)).value().version, 1);
  ASSERT_EQ((*store)->PutModel(Model("site-a", kBody2)).value().version, 2);
  auto third = (*store)->PutModel(Model("site-a", kBody1, "refit"));
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->version, 3);
  EXPECT_EQ(third->id, "fusion-v3-6ca9fbd80414");  // same body, other version: another id
  // Another namespace counts on its own.
  auto other = (*store)->PutModel(Model("site-b", kBody2));
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->version, 1);
  EXPECT_EQ(other->id, "fusion-v1-30acb34ad156");

  auto a = (*store)->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->version, 3);
  EXPECT_EQ(a->description, "refit");
  auto b = (*store)->GetModel("site-b", ModelKind::kFusion);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->body, kBody2);
  EXPECT_EQ(QueryInt(path, "SELECT count(*) FROM models WHERE namespace = 'site-a'"), 3);
  EXPECT_EQ(QueryInt(path, "SELECT count(*) FROM models"), 4);
}

TEST(LtmModels, NotFoundWhenNoneIsStored) {
  TempDir dir;
  auto store = LtmStore::Open(dir.File("ltm.db"));
  ASSERT_TRUE(store.ok());
  auto none = (*store)->GetModel("site-a", ModelKind::kFusion);
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("no fusion model"), std::string::npos) << none.status().message();
  EXPECT_NE(none.status().message().find("site-a"), std::string::npos);
  ASSERT_TRUE((*store)->PutModel(Model("site-a", kBody1)).ok());
  EXPECT_EQ((*store)->GetModel("site-b", ModelKind::kFusion).status().code(), StatusCode::kNotFound);
  // Events of a namespace are no model.
  ASSERT_TRUE((*store)->Add(MakeEvent("site-c", Axis(8, 0), Axis(8, 1))).ok());
  EXPECT_EQ((*store)->GetModel("site-c", ModelKind::kFusion).status().code(), StatusCode::kNotFound);
}

TEST(LtmModels, CommittedWhenOkAndSurvivesReopen) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  std::string body(200000, 'x');
  body[7] = '\0';  // opaque bytes: a NUL stays a NUL
  body[8] = static_cast<char>(0xff);
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->PutModel(Model("site-a", kBody1)).ok());
    ASSERT_TRUE((*store)->PutModel(Model("site-a", body, "big")).ok());
    // Visible to another connection while the store is still open: committed.
    EXPECT_EQ(QueryInt(path, "SELECT max(version) FROM models"), 2);
  }
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto got = (*store)->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->version, 2);
  EXPECT_EQ(got->body, body);
  EXPECT_EQ(got->description, "big");
  auto next = (*store)->PutModel(Model("site-a", kBody2));
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->version, 3) << "versions continue after a reopen";
}

TEST(LtmModels, AVersionTwoFileIsUpgradedInPlace) {
  TempDir dir;
  const std::string path = dir.File("v2.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    LtmEvent old = MakeEvent("site-a", Axis(8, 0), Axis(8, 1), Mode::kStairAscension, 10.0);
    old.id = "old";
    ASSERT_TRUE((*store)->Add(old).ok());
  }
  // As version 2 wrote it: no models table.
  ExecSql(path,
          "DROP TABLE models; DROP TABLE decision_inputs; DROP TABLE decision_feedback; "
          "DROP TABLE decision_configs; DROP TABLE decisions; UPDATE schema_version SET "
          "version = 2;");
  ASSERT_EQ(QueryInt(path, "SELECT count(*) FROM sqlite_master WHERE name = 'models'"), 0);

  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(QueryInt(path, "SELECT version FROM schema_version"), 7);
  auto old = (*store)->Get("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->mode, Mode::kStairAscension);
  EXPECT_EQ((*store)->GetModel("site-a", ModelKind::kFusion).status().code(), StatusCode::kNotFound);
  auto put = (*store)->PutModel(Model("site-a", kBody1));
  ASSERT_TRUE(put.ok()) << put.status().ToString();
  EXPECT_EQ(put->version, 1);
  store->reset();
  auto again = LtmStore::Open(path);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ((*again)->GetModel("site-a", ModelKind::kFusion).value().body, kBody1);
}

TEST(LtmModels, AVersionOneFileIsUpgradedInPlace) {
  TempDir dir;
  const std::string path = dir.File("v1.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->Add(MakeEvent("site-a", Axis(8, 0), Axis(8, 1))).ok());
  }
  ExecSql(path,
          "ALTER TABLE events DROP COLUMN frame_set; ALTER TABLE events DROP COLUMN label_source;"
          "DROP TABLE models; DROP TABLE decision_inputs; DROP TABLE decision_feedback; "
          "DROP TABLE decision_configs; DROP TABLE decisions; UPDATE schema_version SET "
          "version = 1;");
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  EXPECT_EQ(QueryInt(path, "SELECT version FROM schema_version"), 7);
  EXPECT_EQ((*store)->Stats("site-a").value().front().events, 1);
  ASSERT_TRUE((*store)->PutModel(Model("site-a", kBody2)).ok());
  EXPECT_EQ((*store)->GetModel("site-a", ModelKind::kFusion).value().id, "fusion-v1-30acb34ad156");
}

TEST(LtmModels, OversizeOrMalformedModelsAreRefusedAndStoreNothing) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok());

  auto big = (*store)->PutModel(Model("site-a", std::string(kMaxModelBodyBytes + 1, 'x')));
  EXPECT_EQ(big.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(big.status().message().find("at most 1048576 bytes (1 MiB)"), std::string::npos)
      << big.status().message();
  EXPECT_EQ((*store)->PutModel(Model("site-a", "")).status().code(), StatusCode::kInvalidArgument);
  auto long_text =
      (*store)->PutModel(Model("site-a", kBody1, std::string(kMaxModelDescriptionBytes + 1, 'd')));
  EXPECT_EQ(long_text.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(long_text.status().message().find("description"), std::string::npos);

  auto no_ns = (*store)->PutModel(Model("", kBody1));
  EXPECT_EQ(no_ns.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_ns.status().message().find("namespace is empty"), std::string::npos);
  EXPECT_EQ((*store)->PutModel(Model("site\n-a", kBody1)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ((*store)->PutModel(Model(std::string(129, 'n'), kBody1)).status().code(),
            StatusCode::kInvalidArgument);
  StoredModel unknown = Model("site-a", kBody1);
  unknown.kind = static_cast<ModelKind>(7);
  auto bad_kind = (*store)->PutModel(unknown);
  EXPECT_EQ(bad_kind.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_kind.status().message().find("kind 7"), std::string::npos);
  EXPECT_EQ(QueryInt(path, "SELECT count(*) FROM models"), 0) << "a refused put stored something";

  EXPECT_EQ((*store)->GetModel("", ModelKind::kFusion).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ((*store)->GetModel("site-a", static_cast<ModelKind>(0)).status().code(),
            StatusCode::kInvalidArgument);

  // The limits themselves are allowed.
  auto at_limit = (*store)->PutModel(
      Model("site-a", std::string(kMaxModelBodyBytes, 'x'), std::string(kMaxModelDescriptionBytes, 'd')));
  ASSERT_TRUE(at_limit.ok()) << at_limit.status().ToString();
  EXPECT_EQ((*store)->GetModel("site-a", ModelKind::kFusion).value().body.size(), kMaxModelBodyBytes);
}

TEST(LtmModels, ConcurrentPutsGetDistinctVersions) {
  TempDir dir;
  auto store = LtmStore::Open(dir.File("ltm.db"));
  ASSERT_TRUE(store.ok());
  constexpr int kThreads = 4, kEach = 5;
  std::vector<std::vector<std::int64_t>> versions(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i) {
        auto put = (*store)->PutModel(Model("site-a", "{\"t\":" + std::to_string(t) + "}"));
        if (put.ok()) versions[static_cast<std::size_t>(t)].push_back(put->version);
      }
    });
  }
  for (auto& th : threads) th.join();
  std::set<std::int64_t> all;
  for (const auto& v : versions) all.insert(v.begin(), v.end());
  ASSERT_EQ(all.size(), static_cast<std::size_t>(kThreads * kEach));
  EXPECT_EQ(*all.begin(), 1);
  EXPECT_EQ(*all.rbegin(), kThreads * kEach);
  EXPECT_EQ((*store)->GetModel("site-a", ModelKind::kFusion).value().version, kThreads * kEach);
}

TEST(LtmModels, EmbeddedMemoryChecksDeadlinesAndAClosedStore) {
  TempDir dir;
  EmbeddedMemoryConfig cfg;
  cfg.db_path = dir.File("ltm.db");
  auto memory = EmbeddedMemory::Open(cfg);
  ASSERT_TRUE(memory.ok());
  CallOptions past;
  past.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  EXPECT_EQ((*memory)->PutModel(Model("site-a", kBody1), past).status().code(),
            StatusCode::kDeadlineExceeded);
  EXPECT_EQ((*memory)->GetModel("site-a", ModelKind::kFusion).status().code(), StatusCode::kNotFound)
      << "a call past its deadline stored something";
  ASSERT_TRUE((*memory)->PutModel(Model("site-a", kBody1)).ok());
  EXPECT_EQ((*memory)->GetModel("site-a", ModelKind::kFusion, past).status().code(),
            StatusCode::kDeadlineExceeded);
  EXPECT_EQ((*memory)->GetModel("site-a", ModelKind::kFusion).value().body, kBody1);
  ASSERT_TRUE((*memory)->Close().ok());
  EXPECT_EQ((*memory)->GetModel("site-a", ModelKind::kFusion).status().code(), StatusCode::kUnavailable);
  EXPECT_EQ((*memory)->PutModel(Model("site-a", kBody1)).status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace locomem::memory
