// SessionExecutor: per-session order, parallel sessions, limits, shutdown,
// and running a waiting caller's task on its own thread.
#include "locomem/prediction/session_executor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <future>
#include <map>
#include <mutex>
#include <thread>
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

/// A latch the test opens by hand: tasks that wait on it keep their worker
/// (or run slot) busy.
class Gate {
 public:
  void Wait() {
    std::unique_lock l(mu_);
    cv_.wait(l, [&] { return open_; });
  }
  void Open() {
    {
      std::lock_guard l(mu_);
      open_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = false;
};

TEST(SessionExecutor, RunHereRunsAnIdleSessionsTaskOnTheCallingThread) {
  SessionExecutor ex({.workers = 2, .max_pending = 10, .shard_count = 2});
  std::thread::id ran_on;
  ASSERT_TRUE(ex.RunHereOrSubmit("a", [&] { ran_on = std::this_thread::get_id(); }).ok());
  // It has already run when the call returns, on this thread.
  EXPECT_EQ(ran_on, std::this_thread::get_id());
  EXPECT_EQ(ex.pending(), 0u);
}

TEST(SessionExecutor, RunHereQueuesBehindTheSessionsEarlierTasksAndKeepsOrder) {
  SessionExecutor ex({.workers = 2, .max_pending = 10, .shard_count = 2});
  Gate gate;
  std::mutex mu;
  std::vector<int> order;
  std::thread::id second_ran_on;
  ASSERT_TRUE(ex.Submit("a", [&] {
                  gate.Wait();
                  std::lock_guard l(mu);
                  order.push_back(1);
                }).ok());
  // Session "a" is busy: the task must not run here, but after task 1.
  ASSERT_TRUE(ex.RunHereOrSubmit("a", [&] {
                  std::lock_guard l(mu);
                  order.push_back(2);
                  second_ran_on = std::this_thread::get_id();
                }).ok());
  {
    std::lock_guard l(mu);
    EXPECT_TRUE(order.empty());  // returned at once, nothing ran yet
  }
  gate.Open();
  ex.Shutdown();
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  EXPECT_NE(second_ran_on, std::this_thread::get_id());
}

TEST(SessionExecutor, TasksSubmittedWhileOneRunsHereWaitForIt) {
  SessionExecutor ex({.workers = 2, .max_pending = 10, .shard_count = 2});
  std::mutex mu;
  std::vector<int> order;
  std::promise<void> submitted;
  auto submitted_future = submitted.get_future();
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id first_ran_on;
  std::thread other;
  ASSERT_TRUE(ex.RunHereOrSubmit("a", [&] {
                  first_ran_on = std::this_thread::get_id();
                  // While this runs inline, another thread submits to the same session.
                  other = std::thread([&] {
                    EXPECT_TRUE(ex.Submit("a", [&] {
                                    std::lock_guard l(mu);
                                    order.push_back(2);
                                  }).ok());
                    submitted.set_value();
                  });
                  submitted_future.wait();
                  std::this_thread::sleep_for(
                      std::chrono::milliseconds(20));  // a worker would run it now if allowed
                  std::lock_guard l(mu);
                  order.push_back(1);
                }).ok());
  ex.Shutdown();
  if (other.joinable()) other.join();
  EXPECT_EQ(first_ran_on, caller);  // it ran inline (the scenario under test)
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(SessionExecutor, RunHereRespectsTheWorkerLimit) {
  // One run slot, held by a pool task: another session's task must queue,
  // not run beside it on the calling thread.
  SessionExecutor ex({.workers = 1, .max_pending = 10, .shard_count = 2});
  Gate gate;
  std::atomic<int> running{0}, most{0};
  auto track = [&] {
    const int now = ++running;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
  };
  ASSERT_TRUE(ex.Submit("a", [&] {
                  track();
                  gate.Wait();
                  --running;
                }).ok());
  while (running.load() == 0) std::this_thread::yield();  // the pool task holds the slot
  std::thread::id ran_on;
  ASSERT_TRUE(ex.RunHereOrSubmit("b", [&] {
                  track();
                  ran_on = std::this_thread::get_id();
                  --running;
                }).ok());
  EXPECT_EQ(ex.pending(), 2u);  // queued: nothing of "b" ran yet
  gate.Open();
  ex.Shutdown();
  EXPECT_EQ(most.load(), 1);
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(SessionExecutor, RunHereAfterShutdownIsRefused) {
  SessionExecutor ex({.workers = 1, .max_pending = 10, .shard_count = 1});
  ex.Shutdown();
  bool ran = false;
  EXPECT_EQ(ex.RunHereOrSubmit("a", [&] { ran = true; }).code(), StatusCode::kUnavailable);
  EXPECT_FALSE(ran);
}

}  // namespace
}  // namespace locomem::prediction
