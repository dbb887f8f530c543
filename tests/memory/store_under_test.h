// The system of record the LtmStore behaviour tests run against. The same
// test sources are compiled twice: into memory_unit_tests over SQLite, and,
// with LOCOMEM_LTM_TEST_POSTGRES defined, into memory_postgres_tests over a
// real PostgreSQL (support/postgres_server.h).
#pragma once

#include <memory>
#include <string>

#include "locomem/memory/ltm_store.h"
#include "test_util.h"

#ifdef LOCOMEM_LTM_TEST_POSTGRES
#include "support/postgres_server.h"
#endif

namespace locomem::memory::testing {

#ifdef LOCOMEM_LTM_TEST_POSTGRES
using StoreFixtureBase = locomem::testing::PostgresTest;
#else
using StoreFixtureBase = ::testing::Test;
#endif

/// Each test gets its own database: a SQLite file in a temp dir (or
/// ":memory:" for Scratch), or a fresh PostgreSQL database.
class StoreFixture : public StoreFixtureBase {
 protected:
  /// A store for one test; a second call opens a second, independent store
  /// on SQLite (":memory:") and the same database on PostgreSQL.
  Result<std::unique_ptr<LtmStore>> Scratch(LtmConfig config = {}) {
#ifdef LOCOMEM_LTM_TEST_POSTGRES
    return Reopen(std::move(config));
#else
    return LtmStore::Open(":memory:", std::move(config));
#endif
  }
  /// The test's persistent database, opened again on each call.
  Result<std::unique_ptr<LtmStore>> Reopen(LtmConfig config = {}) {
#ifdef LOCOMEM_LTM_TEST_POSTGRES
    if (dsn_.empty()) dsn_ = FreshDatabase();
    config.store = StoreKind::kPostgres;
    config.postgres.dsn = dsn_;
    return LtmStore::Open("", std::move(config));
#else
    return LtmStore::Open(dir_.File("ltm.db"), std::move(config));
#endif
  }

 private:
#ifdef LOCOMEM_LTM_TEST_POSTGRES
  std::string dsn_;
#else
  TempDir dir_;
#endif
};

}  // namespace locomem::memory::testing
