// SessionExecutor: per-session order, parallel sessions, limits, shutdown.
#include "../../services/prediction/session_executor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <vector>

namespace locomem::prediction {
namespace {

TEST(SessionExecutor, KeepsOrderPerSessionAcrossManySessions) {
  SessionExecutor ex({.workers = 4, .max_pending = 100000, .shard_count = 8});
  std::mutex mu;
  std::map<std::string, std::vector<int>> seen;
  std::map<std::string, int> running;  // concurrent tasks per session (must stay <= 1)
  std::atomic<bool> overlap{false};
  const int kSessions = 20, kTasks = 50;
  for (int t = 0; t < kTasks; ++t) {
    for (int s = 0; s < kSessions; ++s) {
      const std::string id = "s" + std::to_string(s);
      ASSERT_TRUE(ex.Submit(id, [&, id, t] {
                      {
                        std::lock_guard lock(mu);
                        if (++running[id] > 1) overlap = true;
                      }
                      std::lock_guard lock(mu);
                      seen[id].push_back(t);
                      --running[id];
                    }).ok());
    }
  }
  ex.Shutdown();
  EXPECT_FALSE(overlap.load());
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kSessions));
  for (const auto& [id, order] : seen) {
    ASSERT_EQ(order.size(), static_cast<std::size_t>(kTasks)) << id;
    for (int t = 0; t < kTasks; ++t) EXPECT_EQ(order[static_cast<std::size_t>(t)], t) << id;
  }
}

TEST(SessionExecutor, RejectsBeyondMaxPendingAndAfterShutdown) {
  SessionExecutor ex({.workers = 1, .max_pending = 2, .shard_count = 1});
  std::mutex gate;
  gate.lock();  // the first task blocks until released, so the queue fills up
  ASSERT_TRUE(ex.Submit("a", [&] { std::lock_guard l(gate); }).ok());
  ASSERT_TRUE(ex.Submit("b", [] {}).ok());
  const Status full = ex.Submit("c", [] {});
  EXPECT_EQ(full.code(), StatusCode::kResourceExhausted);
  gate.unlock();
  ex.Shutdown();
  EXPECT_EQ(ex.pending(), 0u);
  EXPECT_EQ(ex.Submit("d", [] {}).code(), StatusCode::kUnavailable);
}

TEST(SessionExecutor, ShutdownRunsEverythingAccepted) {
  std::atomic<int> done{0};
  {
    SessionExecutor ex({.workers = 2, .max_pending = 1000, .shard_count = 4});
    for (int i = 0; i < 300; ++i) ASSERT_TRUE(ex.Submit("s" + std::to_string(i % 7), [&] { ++done; }).ok());
  }  // destructor = Shutdown
  EXPECT_EQ(done.load(), 300);
}

}  // namespace
}  // namespace locomem::prediction
