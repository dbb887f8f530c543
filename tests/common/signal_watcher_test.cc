// SignalWatcher: the one SIGINT/SIGTERM watcher of the services and the CLI.
#include "locomem/signal_watcher.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>

namespace locomem {
namespace {

using std::chrono::milliseconds;

TEST(SignalWatcher, NothingHappensUntilASignalOrATrigger) {
  SignalWatcher watcher;
  EXPECT_FALSE(watcher.requested().load());
  EXPECT_EQ(watcher.WaitFor(milliseconds(50)), -1);
  EXPECT_EQ(watcher.signal_number(), -1);
}

TEST(SignalWatcher, TriggerWakesTheWaiterWithZero) {
  SignalWatcher watcher;
  watcher.Trigger();
  EXPECT_TRUE(watcher.requested().load());
  EXPECT_EQ(watcher.Wait(), 0);
}

TEST(SignalWatcher, AProcessSignalIsReceivedCountedAndReported) {
  std::atomic<int> calls{0};
  std::atomic<int> last_count{0};
  SignalWatcher watcher([&](int signo, int count) {
    EXPECT_EQ(signo, SIGTERM);
    last_count = count;
    ++calls;
  });
  // Process-directed: every thread of this test binary blocks SIGTERM (the
  // watcher was constructed first), so only the watcher can take it.
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  EXPECT_EQ(watcher.WaitFor(milliseconds(5000)), SIGTERM);
  EXPECT_TRUE(watcher.requested().load());
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  for (int i = 0; i < 100 && calls.load() < 2; ++i) std::this_thread::sleep_for(milliseconds(20));
  EXPECT_EQ(calls.load(), 2);
  EXPECT_EQ(last_count.load(), 2);
  // The first signal stays the one reported.
  EXPECT_EQ(watcher.signal_number(), SIGTERM);
}

TEST(SignalWatcher, TheDestructorRestoresTheSignalMask) {
  sigset_t before;
  pthread_sigmask(SIG_SETMASK, nullptr, &before);
  ASSERT_EQ(sigismember(&before, SIGINT), 0);
  {
    SignalWatcher watcher;
    sigset_t during;
    pthread_sigmask(SIG_SETMASK, nullptr, &during);
    EXPECT_EQ(sigismember(&during, SIGINT), 1);
    EXPECT_EQ(sigismember(&during, SIGTERM), 1);
  }
  sigset_t after;
  pthread_sigmask(SIG_SETMASK, nullptr, &after);
  EXPECT_EQ(sigismember(&after, SIGINT), 0);
  EXPECT_EQ(sigismember(&after, SIGTERM), 0);
}

}  // namespace
}  // namespace locomem
