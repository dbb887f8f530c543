// SessionExecutor: tenants take turns, gated tasks hold their session's place
// without a worker, niced worker threads.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "locomem/prediction/session_executor.h"

namespace locomem::prediction {
namespace {

// One worker, blocked by a first task while both tenants queue: tenant A a
// burst over many sessions, tenant B a few events. Once released, B's events
// run in alternation with A's, not after A's whole burst.
TEST(SessionExecutorFairness, TenantsTakeTurnsSoOneBurstCannotStarveAnother) {
  SessionExecutor ex({.workers = 1, .max_pending = 1000, .shard_count = 4});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  ASSERT_TRUE(ex.Submit(SessionExecutor::Lane{"blocker", "a"}, [released] { released.wait(); }).ok());
  std::mutex mu;
  std::vector<std::string> order;
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(ex.Submit(SessionExecutor::Lane{"a-" + std::to_string(i % 50), "a"}, [&] {
                    std::lock_guard lock(mu);
                    order.push_back("a");
                  }).ok());
  }
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(ex.Submit(SessionExecutor::Lane{"b-" + std::to_string(i), "b"}, [&] {
                    std::lock_guard lock(mu);
                    order.push_back("b");
                  }).ok());
  }
  release.set_value();
  ex.Shutdown();
  ASSERT_EQ(order.size(), 205u);
  std::size_t last_b = 0;
  for (std::size_t i = 0; i < order.size(); ++i)
    if (order[i] == "b") last_b = i;
  // Alternating turns: B's fifth event runs within the first ten.
  EXPECT_LT(last_b, 10u) << "tenant b waited behind tenant a's burst";
}

TEST(SessionExecutorFairness, AGatedTaskHoldsItsSessionsPlaceWithoutAWorker) {
  SessionExecutor ex({.workers = 1, .max_pending = 100, .shard_count = 2});
  std::mutex mu;
  std::vector<std::string> order;
  auto record = [&](std::string what) {
    return [&, what] {
      std::lock_guard lock(mu);
      order.push_back(what);
    };
  };
  auto gate = ex.SubmitGated(SessionExecutor::Lane{"s", ""}, record("s1"));
  ASSERT_TRUE(gate.ok());
  ASSERT_TRUE(ex.Submit("s", record("s2")).ok());  // behind the closed task
  // The session runs nothing, and the worker serves another session meanwhile.
  std::promise<void> other_ran;
  ASSERT_TRUE(ex.Submit("t", [&] { other_ran.set_value(); }).ok());
  other_ran.get_future().wait();
  {
    std::lock_guard lock(mu);
    EXPECT_TRUE(order.empty());
  }
  // RunHereOrSubmit does not pass a held place either.
  std::atomic<bool> ran_here{false};
  const auto caller = std::this_thread::get_id();
  ASSERT_TRUE(ex.RunHereOrSubmit("s", [&] {
                  ran_here = std::this_thread::get_id() == caller;
                  std::lock_guard lock(mu);
                  order.push_back("s3");
                }).ok());
  EXPECT_FALSE(ran_here.load());
  (*gate)->Open();
  ex.Shutdown();
  EXPECT_EQ(order, (std::vector<std::string>{"s1", "s2", "s3"}));
}

TEST(SessionExecutorFairness, ADroppedGateOpensAndShutdownWaitsForGates) {
  SessionExecutor ex({.workers = 2, .max_pending = 100, .shard_count = 2});
  std::atomic<int> ran{0};
  {
    auto gate = ex.SubmitGated(SessionExecutor::Lane{"s", ""}, [&] { ++ran; });
    ASSERT_TRUE(gate.ok());
    EXPECT_EQ(ex.pending(), 1u);
  }  // dropped unopened: opened
  auto later = ex.SubmitGated(SessionExecutor::Lane{"u", ""}, [&] { ++ran; });
  ASSERT_TRUE(later.ok());
  std::thread opener([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    (*later)->Open();
  });
  ex.Shutdown();  // returns only once the gated task ran
  opener.join();
  EXPECT_EQ(ran.load(), 2);
}

TEST(SessionExecutorFairness, WorkerThreadsRunAtTheConfiguredNiceValue) {
  SessionExecutor ex({.workers = 1, .max_pending = 10, .shard_count = 1, .thread_nice = 7});
  std::promise<int> nice_value;
  ASSERT_TRUE(ex.Submit("s", [&] {
                  errno = 0;
                  nice_value.set_value(getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))));
                }).ok());
  const int own = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  const int seen = nice_value.get_future().get();
  // 7, unless the test itself runs nicer and may not lower it (not root).
  EXPECT_TRUE(seen == 7 || (own > 7 && seen == own)) << seen;
}

}  // namespace
}  // namespace locomem::prediction
