// ShortTermMemory: windowing, pruning, ordering, backwards rejection,
// idle eviction, the per-session cap, context lines, concurrency.
#include "locomem/memory/stm.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::MakeEntry;

TEST(StmTest, KeepsEntriesInsideTheWindowNewestFirst) {
  ShortTermMemory stm;
  ASSERT_TRUE(stm.Append("w1", MakeEntry(0.0)).ok());
  ASSERT_TRUE(stm.Append("w1", MakeEntry(10.0, Mode::kStairAscension)).ok());
  ASSERT_TRUE(stm.Append("w1", MakeEntry(44.0, Mode::kStandingUp)).ok());
  StmContext c = stm.Context("w1", std::nullopt);
  ASSERT_EQ(c.entries.size(), 3U);
  EXPECT_DOUBLE_EQ(c.entries[0].timestamp, 44.0);
  EXPECT_DOUBLE_EQ(c.entries[1].timestamp, 10.0);
  EXPECT_DOUBLE_EQ(c.entries[2].timestamp, 0.0);
  ASSERT_EQ(c.lines.size(), 3U);
}

TEST(StmTest, AppendPrunesEntriesOlderThanRetention) {
  ShortTermMemory stm;
  ASSERT_TRUE(stm.Append("w1", MakeEntry(0.0)).ok());
  ASSERT_TRUE(stm.Append("w1", MakeEntry(5.0)).ok());
  auto n = stm.Append("w1", MakeEntry(50.0));  // window [5, 50]
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 2);
  n = stm.Append("w1", MakeEntry(50.001));
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 2);  // 5.0 is now older than 45 s
  StmContext c = stm.Context("w1", std::nullopt);
  ASSERT_EQ(c.entries.size(), 2U);
  EXPECT_DOUBLE_EQ(c.entries[1].timestamp, 50.0);
}

TEST(StmTest, ReadAsOfFiltersToTheWindowEndingThen) {
  ShortTermMemory stm;
  for (double t : {0.0, 20.0, 40.0, 60.0}) ASSERT_TRUE(stm.Append("w", MakeEntry(t)).ok());
  // Append at 60 pruned 0.0 (older than 15). A read of the past only filters.
  StmContext past = stm.Context("w", 30.0);
  ASSERT_EQ(past.entries.size(), 1U);
  EXPECT_DOUBLE_EQ(past.entries[0].timestamp, 20.0);
  // A read at a later time (the next event's capture time) prunes for good.
  StmContext later = stm.Context("w", 100.0);
  ASSERT_EQ(later.entries.size(), 1U);
  EXPECT_DOUBLE_EQ(later.entries[0].timestamp, 60.0);
  EXPECT_EQ(stm.Context("w", 60.0).entries.size(), 1U);  // 20 and 40 are gone
}

TEST(StmTest, RejectsBackwardsTimestampsWithoutChangingTheSession) {
  ShortTermMemory stm;
  ASSERT_TRUE(stm.Append("w", MakeEntry(10.0)).ok());
  auto r = stm.Append("w", MakeEntry(9.5));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("backwards"), std::string::npos) << r.status().message();
  EXPECT_EQ(stm.Context("w", std::nullopt).entries.size(), 1U);
  EXPECT_TRUE(stm.Append("w", MakeEntry(10.0, Mode::kSittingDown, "same-time")).ok());  // equal is fine
  EXPECT_EQ(stm.Context("w", std::nullopt).entries.front().event_id, "same-time");
}

TEST(StmTest, ContextReportsTheSessionsNewestTimeEvenWhenReadAsOfEarlier) {
  ShortTermMemory stm;
  EXPECT_FALSE(stm.Context("w", std::nullopt).newest_timestamp.has_value());  // no session
  ASSERT_TRUE(stm.Append("w", MakeEntry(10.0)).ok());
  ASSERT_TRUE(stm.Append("w", MakeEntry(30.0)).ok());
  const StmContext earlier = stm.Context("w", 20.0);
  ASSERT_EQ(earlier.entries.size(), 1U);  // only the entry at 10 s is as of 20 s
  ASSERT_TRUE(earlier.newest_timestamp.has_value());
  EXPECT_DOUBLE_EQ(*earlier.newest_timestamp, 30.0);
  EXPECT_DOUBLE_EQ(*stm.Context("w", std::nullopt).newest_timestamp, 30.0);
}

TEST(StmTest, RejectsBadInput) {
  ShortTermMemory stm;
  EXPECT_EQ(stm.Append("", MakeEntry(1.0)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(stm.Append("w", MakeEntry(std::nan(""))).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(stm.SessionCount(), 0U);
}

TEST(StmTest, SessionsAreIndependent) {
  ShortTermMemory stm;
  ASSERT_TRUE(stm.Append("a", MakeEntry(100.0)).ok());
  ASSERT_TRUE(stm.Append("b", MakeEntry(1.0)).ok());  // b's clock is its own
  EXPECT_EQ(stm.Context("a", std::nullopt).entries.size(), 1U);
  EXPECT_EQ(stm.Context("b", std::nullopt).entries.size(), 1U);
  EXPECT_TRUE(stm.Context("nobody", std::nullopt).entries.empty());
  EXPECT_TRUE(stm.Clear("a"));
  EXPECT_FALSE(stm.Clear("a"));
  auto list = stm.List();
  ASSERT_EQ(list.size(), 1U);
  EXPECT_EQ(list[0].session_id, "b");
  EXPECT_EQ(list[0].entries, 1);
  EXPECT_DOUBLE_EQ(list[0].newest_timestamp, 1.0);
}

TEST(StmTest, EnforcesThePerSessionCap) {
  StmConfig cfg;
  cfg.max_entries_per_session = 3;
  ShortTermMemory stm(cfg);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(stm.Append("w", MakeEntry(i * 0.1)).ok());
  StmContext c = stm.Context("w", std::nullopt);
  ASSERT_EQ(c.entries.size(), 3U);
  EXPECT_NEAR(c.entries[0].timestamp, 0.9, 1e-9);
  EXPECT_NEAR(c.entries[2].timestamp, 0.7, 1e-9);
}

TEST(StmTest, EvictsIdleSessionsOnTheInjectedClock) {
  auto now = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::time_point{});
  StmConfig cfg;
  cfg.idle_eviction = std::chrono::minutes(10);
  ShortTermMemory stm(cfg, [now] { return *now; });
  ASSERT_TRUE(stm.Append("old", MakeEntry(1.0)).ok());
  *now += std::chrono::minutes(6);
  ASSERT_TRUE(stm.Append("young", MakeEntry(1.0)).ok());
  *now += std::chrono::minutes(5);  // old idle 11 min, young 5 min
  EXPECT_EQ(stm.EvictIdle(), 1U);
  auto list = stm.List();
  ASSERT_EQ(list.size(), 1U);
  EXPECT_EQ(list[0].session_id, "young");
  // Reading counts as activity.
  *now += std::chrono::minutes(4);  // young idle 9 min
  EXPECT_EQ(stm.Context("young", std::nullopt).entries.size(), 1U);
  *now += std::chrono::minutes(9);
  EXPECT_EQ(stm.EvictIdle(), 0U);
  *now += std::chrono::minutes(2);
  EXPECT_TRUE(stm.Context("young", std::nullopt).entries.empty());  // expired on read
}

TEST(StmTest, ContextLinesHaveTheExactFormat) {
  StmEntry e = MakeEntry(12.3456, Mode::kConstructionLadderDown);
  e.environment = "industrial";
  e.primary_object = "construction ladder";
  EXPECT_EQ(FormatStmLine(e),
            "At 12.346s: Construction Ladder Down Climbing in a industrial environment, interacting with a "
            "construction ladder");
  EXPECT_EQ(FormatStmTimestamp(1765674000.25), "01:00:00.250Z");
}

TEST(StmTest, ConcurrentSessionsDoNotInterfere) {
  ShortTermMemory stm;
  constexpr int kThreads = 8;
  constexpr int kAppends = 500;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      const std::string id = "worker-" + std::to_string(t);
      for (int i = 0; i < kAppends; ++i) {
        if (!stm.Append(id, MakeEntry(i * 0.1)).ok()) ++failures;
        if (i % 50 == 0) (void)stm.Context(id, std::nullopt);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
  auto list = stm.List();
  ASSERT_EQ(list.size(), static_cast<std::size_t>(kThreads));
  for (const auto& s : list) {
    EXPECT_EQ(s.entries, 256);  // default cap; 500 entries span 50 s but the cap binds first
    EXPECT_NEAR(s.newest_timestamp, (kAppends - 1) * 0.1, 1e-9);
  }
}

}  // namespace
}  // namespace locomem::memory
