// Edits an LTM SQLite file behind the store's back (tampering, old schema
// versions): the tests that check what the store or the chain then say.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

namespace locomem::memory::testing {

/// Runs `sql` (one or more statements) on the file at `path`; a failure is a test failure.
inline void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

}  // namespace locomem::memory::testing
