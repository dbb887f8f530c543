// The StmStore contract, run against the store `stm.store` names: compiled
// into memory_unit_tests over the in-process STM and, with
// LOCOMEM_LTM_TEST_POSTGRES, into memory_postgres_tests over a real
// PostgreSQL, where two stores on one database stand for two memory
// replicas: one session's STM is shared, its order is capture order whichever
// replica appends, and a database restart costs the call in flight only.
#include "locomem/memory/stm_store.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "test_util.h"

#ifdef LOCOMEM_LTM_TEST_POSTGRES
#include "support/postgres_server.h"
#endif

namespace locomem::memory {
namespace {

using testing::MakeEntry;

#ifdef LOCOMEM_LTM_TEST_POSTGRES
using StmFixtureBase = locomem::testing::PostgresTest;
#else
using StmFixtureBase = ::testing::Test;
#endif

class StmStoreTest : public StmFixtureBase {
 protected:
  /// A store on the test's database. On PostgreSQL a second call opens a
  /// second store on the same database (another replica); in process each
  /// store is its own.
  std::unique_ptr<StmStore> Open(StmConfig config = {}) {
#ifdef LOCOMEM_LTM_TEST_POSTGRES
    if (dsn_.empty()) dsn_ = FreshDatabase();
    config.store = StmStoreKind::kPostgres;
    PostgresOptions pg;
    pg.dsn = dsn_;
    auto store = OpenStm(config, pg);
#else
    auto store = OpenStm(config, {});
#endif
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    return store.ok() ? std::move(*store) : nullptr;
  }

 private:
#ifdef LOCOMEM_LTM_TEST_POSTGRES
  std::string dsn_;
#endif
};

/// The value of an OK result, or `fallback` (the failure is reported).
template <typename T>
T Or(const Result<T>& r, T fallback) {
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : fallback;
}

std::vector<double> Times(const StmContext& c) {
  std::vector<double> out;
  for (const auto& e : c.entries) out.push_back(e.timestamp);
  return out;
}

TEST_F(StmStoreTest, KeepsTheWindowNewestFirstAndCountsEveryEventOfTheSession) {
  auto stm = Open();
  ASSERT_NE(stm, nullptr);
  for (double t : {0.0, 10.0, 44.0, 50.0}) ASSERT_TRUE(stm->Append("w1", MakeEntry(t)).ok());
  auto c = stm->Context("w1", std::nullopt);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(Times(*c), (std::vector<double>{50.0, 44.0, 10.0}));  // 0.0 left the 45 s window
  EXPECT_EQ(c->lines.size(), 3U);
  ASSERT_TRUE(c->newest_timestamp.has_value());
  EXPECT_DOUBLE_EQ(*c->newest_timestamp, 50.0);
  EXPECT_EQ(c->session_events, 4);  // the pruned one still counts as a cycle

  auto earlier = stm->Context("w1", 12.0);  // an earlier moment only filters
  ASSERT_TRUE(earlier.ok());
  EXPECT_EQ(Times(*earlier), (std::vector<double>{10.0}));  // 0.0 was pruned for good
  EXPECT_DOUBLE_EQ(earlier->newest_timestamp.value_or(0), 50.0);
}

TEST_F(StmStoreTest, KeepsEveryFieldOfAnEntry) {
  auto stm = Open();
  ASSERT_NE(stm, nullptr);
  StmEntry e = MakeEntry(3.5, Mode::kConstructionLadderDown, "ev-7");
  e.command = "climbing down 'the' ladder; DROP TABLE stm_entries";
  e.short_summary = "down the ladder";
  e.scores = Scores{0.91, 0.12, 0.05, 0.8};
  ASSERT_TRUE(stm->Append("w1", e).ok());
  auto c = stm->Context("w1", std::nullopt);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->entries.size(), 1U);
  const StmEntry& got = c->entries[0];
  EXPECT_EQ(got.event_id, "ev-7");
  EXPECT_EQ(got.mode, Mode::kConstructionLadderDown);
  EXPECT_EQ(got.command, e.command);
  EXPECT_EQ(got.environment, "construction");
  EXPECT_EQ(got.primary_object, "ladder");
  EXPECT_EQ(got.short_summary, "down the ladder");
  EXPECT_DOUBLE_EQ(got.scores.confidence, 0.91);
  EXPECT_DOUBLE_EQ(got.scores.vagueness, 0.12);
  EXPECT_DOUBLE_EQ(got.scores.discrepancy, 0.05);
  EXPECT_DOUBLE_EQ(got.scores.importance, 0.8);
  EXPECT_EQ(c->lines[0], FormatStmLine(got));
}

TEST_F(StmStoreTest, RefusesAnEntryOlderThanTheNewestAndChangesNothing) {
  auto stm = Open();
  ASSERT_NE(stm, nullptr);
  ASSERT_TRUE(stm->Append("w1", MakeEntry(20.0)).ok());
  ASSERT_TRUE(stm->Append("w1", MakeEntry(20.0, Mode::kStandingUp)).ok());  // equal: arrival order
  auto refused = stm->Append("w1", MakeEntry(19.0));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("goes backwards"), std::string::npos);
  auto c = stm->Context("w1", std::nullopt);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->entries.size(), 2U);
  EXPECT_EQ(c->entries[0].mode, Mode::kStandingUp);  // the later of two equal times first
  EXPECT_EQ(c->session_events, 2);
  EXPECT_FALSE(stm->Append("", MakeEntry(1.0)).ok());
  EXPECT_FALSE(stm->Append("w1", MakeEntry(std::nan(""))).ok());
}

TEST_F(StmStoreTest, CapsEntriesPerSessionAndClearsAndListsSessions) {
  StmConfig config;
  config.max_entries_per_session = 3;
  auto stm = Open(config);
  ASSERT_NE(stm, nullptr);
  int left = 0;
  for (int i = 0; i < 6; ++i) {
    auto n = stm->Append("b-session", MakeEntry(static_cast<double>(i)));
    ASSERT_TRUE(n.ok());
    left = *n;
  }
  EXPECT_EQ(left, 3);
  ASSERT_TRUE(stm->Append("a-session", MakeEntry(1.0)).ok());
  auto c = stm->Context("b-session", std::nullopt);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(Times(*c), (std::vector<double>{5.0, 4.0, 3.0}));
  auto list = stm->List();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2U);
  EXPECT_EQ((*list)[0].session_id, "a-session");
  EXPECT_EQ((*list)[1].entries, 3);
  EXPECT_DOUBLE_EQ((*list)[1].newest_timestamp, 5.0);
  EXPECT_EQ(Or(stm->SessionCount(), std::size_t{0}), 2U);

  EXPECT_TRUE(Or(stm->Clear("b-session"), false));
  EXPECT_FALSE(Or(stm->Clear("b-session"), true));
  auto gone = stm->Context("b-session", std::nullopt);
  ASSERT_TRUE(gone.ok());
  EXPECT_TRUE(gone->entries.empty());
  EXPECT_FALSE(gone->newest_timestamp.has_value());
  EXPECT_EQ(gone->session_events, 0);
  // A cleared session starts afresh: an earlier time is accepted again.
  EXPECT_TRUE(stm->Append("b-session", MakeEntry(0.5)).ok());
}

TEST_F(StmStoreTest, ConcurrentAppendersToOneSessionEndInCaptureOrder) {
  // Two appenders (two replicas on PostgreSQL, two threads in process) race
  // on one session with interleaved capture times. Whatever is accepted is in
  // capture order, each refusal is FAILED_PRECONDITION, and the sequence
  // counts exactly the accepted ones.
  StmConfig config;
  config.retention_seconds = 1e6;
  config.max_entries_per_session = 1000;
  auto a = Open(config);
  auto b = Open(config);
  ASSERT_TRUE(a != nullptr && b != nullptr);
  StmStore* target_b = b.get();
#ifndef LOCOMEM_LTM_TEST_POSTGRES
  target_b = a.get();  // in process only one store can hold the session
#endif
  std::atomic<int> accepted{0};
  std::atomic<int> other_errors{0};
  auto run = [&](StmStore* stm, int parity) {
    for (int i = parity; i < 200; i += 2) {
      auto r = stm->Append("shared", MakeEntry(static_cast<double>(i)));
      if (r.ok()) {
        ++accepted;
      } else if (r.status().code() != StatusCode::kFailedPrecondition) {
        ++other_errors;
      }
    }
  };
  std::thread t1(run, a.get(), 0);
  std::thread t2(run, target_b, 1);
  t1.join();
  t2.join();
  EXPECT_EQ(other_errors.load(), 0);
  auto c = target_b->Context("shared", std::nullopt);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(static_cast<int>(c->entries.size()), accepted.load());
  EXPECT_EQ(c->session_events, accepted.load());
  for (std::size_t i = 1; i < c->entries.size(); ++i) {
    EXPECT_GT(c->entries[i - 1].timestamp, c->entries[i].timestamp) << "at " << i;
  }
}

#ifdef LOCOMEM_LTM_TEST_POSTGRES
TEST_F(StmStoreTest, TwoReplicasShareOneSessionInTurn) {
  auto a = Open();
  auto b = Open();
  ASSERT_TRUE(a != nullptr && b != nullptr);
  // Events of one session alternate between replicas, as behind a load balancer.
  for (int i = 0; i < 6; ++i) {
    StmStore& replica = i % 2 == 0 ? *a : *b;
    auto before = replica.Context("w", static_cast<double>(i));
    ASSERT_TRUE(before.ok());
    EXPECT_EQ(before->session_events, i) << "replica " << (i % 2 == 0 ? "A" : "B") << " at event " << i;
    ASSERT_TRUE(replica.Append("w", MakeEntry(static_cast<double>(i))).ok());
  }
  auto from_a = a->Context("w", std::nullopt);
  ASSERT_TRUE(from_a.ok());
  EXPECT_EQ(Times(*from_a), (std::vector<double>{5, 4, 3, 2, 1, 0}));
  // A replica that sees an event older than one the other took refuses it.
  auto late = b->Append("w", MakeEntry(4.5));
  EXPECT_EQ(late.status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(StmStoreTest, IdleSessionsAreEvictedByTheDatabasesClock) {
  StmConfig config;
  config.idle_eviction = std::chrono::milliseconds(300);
  auto stm = Open(config);
  ASSERT_NE(stm, nullptr);
  ASSERT_TRUE(stm->Append("idle", MakeEntry(30.0)).ok());
  ASSERT_TRUE(stm->Append("busy", MakeEntry(30.0)).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Touched after its idle time: it starts afresh, an earlier time is accepted.
  EXPECT_TRUE(stm->Append("busy", MakeEntry(1.0)).ok());
  auto c = stm->Context("busy", std::nullopt);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->session_events, 1);
  EXPECT_EQ(Or(stm->EvictIdle(), std::size_t{0}), 1U);  // "idle"
  EXPECT_EQ(Or(stm->SessionCount(), std::size_t{0}), 1U);
}

TEST_F(StmStoreTest, ADatabaseRestartCostsOnlyTheCallInFlight) {
  auto stm = Open();
  ASSERT_NE(stm, nullptr);
  ASSERT_TRUE(stm->Append("w", MakeEntry(1.0)).ok());
  std::string error;
  ASSERT_TRUE(server().Restart(&error)) << error;
  // Each pooled connection notices the restart once, then reconnects.
  int failures = 0;
  bool appended = false;
  for (int attempt = 0; attempt < 10 && !appended; ++attempt) {
    auto r = stm->Append("w", MakeEntry(2.0 + attempt));
    appended = r.ok();
    if (!appended) {
      ++failures;
      EXPECT_EQ(r.status().code(), StatusCode::kUnavailable) << r.status().ToString();
    }
  }
  EXPECT_TRUE(appended);
  EXPECT_LE(failures, static_cast<int>(StmConfig{}.postgres_connections));
  // A clean restart keeps UNLOGGED tables: the session is still there.
  auto c = stm->Context("w", std::nullopt);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->session_events, 2);
}

TEST_F(StmStoreTest, AnUnreachableDatabaseIsUnavailableAtOpen) {
  StmConfig config;
  config.store = StmStoreKind::kPostgres;
  PostgresOptions pg;
  pg.dsn = "host=127.0.0.1 port=1 dbname=none connect_timeout=2";
  auto store = OpenStm(config, pg);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kUnavailable);
  EXPECT_FALSE(OpenStm(config, PostgresOptions{}).ok());  // no DSN at all
}
#endif

}  // namespace
}  // namespace locomem::memory
