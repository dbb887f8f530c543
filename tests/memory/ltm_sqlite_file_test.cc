// The SQLite system of record: unknown schema versions, foreign and corrupt
// files are refused with a clear message.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

#include "locomem/memory/ltm_store.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::TempDir;

void SetSchemaVersion(const std::string& path, int version) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string sql = "UPDATE schema_version SET version = " + std::to_string(version);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

TEST(LtmSqliteFileTest, UnknownSchemaVersionFailsClearly) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  { ASSERT_TRUE(LtmStore::Open(path).ok()); }
  SetSchemaVersion(path, 99);
  auto store = LtmStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("schema version 99"), std::string::npos)
      << store.status().message();
  EXPECT_NE(store.status().message().find(path), std::string::npos);
}

TEST(LtmSqliteFileTest, ForeignOrCorruptFilesAreRefused) {
  TempDir dir;
  const std::string foreign = dir.File("foreign.db");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  auto r = LtmStore::Open(foreign);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("not a locomem LTM store"), std::string::npos);

  const std::string garbage = dir.File("garbage.db");
  std::ofstream(garbage) << std::string(8192, 'x');
  r = LtmStore::Open(garbage);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << r.status().ToString();
}

}  // namespace
}  // namespace locomem::memory
