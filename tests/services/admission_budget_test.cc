// The decision budget as the wearer sees it: an event's late arrival is
// taken off its budget (measured against its own session, so a skewed
// glasses clock does not count), the run is left room, and the waits the
// admission estimates are corrected by the waits it observes. Also the
// timer that answers an event at its latest start.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>

#include "locomem/prediction/admission_control.h"
#include "locomem/prediction/arrival_lateness.h"
#include "locomem/prediction/deadline_timer.h"

namespace locomem::prediction {
namespace {

using namespace std::chrono_literals;
using Micros = std::chrono::microseconds;

TEST(ArrivalLateness, AConstantClockSkewIsNotLateness) {
  ArrivalLateness late;
  // A session whose glasses run 5 s behind: every event looks 5 s old.
  for (int i = 0; i < 40; ++i)
    EXPECT_LE(late.Observe("skewed", Micros(5'000'000 + (i % 3) * 100)).count(), 200);
  // One whose clock is ahead: negative ages are a baseline too.
  EXPECT_EQ(late.Observe("ahead", Micros(-2'000'000)), Micros(0));
  EXPECT_EQ(late.Observe("ahead", Micros(-1'999'000)), Micros(1000));
}

TEST(ArrivalLateness, AnEventSlowerThanItsSessionsRecentBestIsLateByTheDifference) {
  ArrivalLateness late;
  EXPECT_EQ(late.Observe("s", Micros(3000)), Micros(0));  // a first event sets the baseline
  EXPECT_EQ(late.Observe("s", Micros(2000)), Micros(0));  // a faster one lowers it
  EXPECT_EQ(late.Observe("s", Micros(252'000)), Micros(250'000));
  EXPECT_EQ(late.Observe("other", Micros(252'000)), Micros(0));  // sessions do not share a baseline
}

TEST(ArrivalLateness, AClockSteppedBackIsForgivenAfterAWindowOfEvents) {
  ArrivalLateness late;
  late.Observe("s", Micros(1000));
  // The glasses' clock is stepped back by 2 s: events now look 2 s older.
  std::vector<std::int64_t> seen;
  for (std::size_t i = 0; i < ArrivalLateness::kWindow + 1; ++i)
    seen.push_back(late.Observe("s", Micros(2'001'000)).count());
  EXPECT_EQ(seen.front(), 2'000'000);  // late while the old baseline is in the window
  EXPECT_EQ(seen.back(), 0);           // then the new offset is the baseline
}

TEST(ArrivalLateness, ForgetsIdleSessionsAndKeepsAtMostItsCap) {
  ArrivalLateness::Options o;
  o.max_sessions = 8;
  o.shard_count = 1;
  o.idle_timeout = 60s;
  ArrivalLateness late(o);
  const auto t0 = ArrivalLateness::Clock::now();
  for (int i = 0; i < 20; ++i) late.Observe("s" + std::to_string(i), Micros(1000), t0);
  EXPECT_EQ(late.size(), 8u);  // the least recently seen went first
  late.Observe("fresh", Micros(1000), t0 + 61s);
  EXPECT_EQ(late.size(), 1u);  // the others were idle past the timeout
  late.Forget("fresh");
  EXPECT_EQ(late.size(), 0u);
}

AdmissionControl::Options Budgeted(std::chrono::milliseconds budget) {
  AdmissionControl::Options o;
  o.decision_budget = budget;
  o.workers = 1;
  o.initial_run_estimate = 10ms;
  return o;
}

TEST(AdmissionBudget, TimeSpentBeforeArrivalIsTakenOffTheBudget) {
  AdmissionControl admission(Budgeted(300ms));
  const auto deadline = AdmissionControl::Clock::now() + 10s;
  auto on_time = admission.Admit(deadline, "", {}, nullptr, Micros(0));
  ASSERT_TRUE(on_time.ok()) << on_time.status().ToString();
  ShedReason why{};
  AdmissionControl::Queue queue;
  queue.pending = 20;  // about 200 ms of work ahead
  auto late = admission.Admit(deadline, "", queue, &why, Micros(150'000));
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(why, ShedReason::kWouldStartLate);
  EXPECT_EQ(late.status().reason(), StatusReason::kOverloaded);
  EXPECT_NE(late.status().message().find("150 ms later than its session's recent events"), std::string::npos)
      << late.status().message();
  // The same queue without the late arrival fits.
  EXPECT_TRUE(admission.Admit(deadline, "", queue, &why, Micros(0)).ok());
}

TEST(AdmissionBudget, TheLatestStartLeavesRoomForTheRun) {
  AdmissionControl admission(Budgeted(300ms));
  const auto before = AdmissionControl::Clock::now();
  auto t = admission.Admit(before + 10s, "", {});
  ASSERT_TRUE(t.ok());
  // Twice the run estimate (10 ms) is kept for the run itself.
  EXPECT_LE(t->start_by, AdmissionControl::Clock::now() + 300ms - 20ms);
  EXPECT_GT(t->start_by, before + 300ms - 20ms - 50ms);
}

TEST(AdmissionBudget, WaitsLongerThanEstimatedMakeTheEstimateLonger) {
  AdmissionControl admission(Budgeted(300ms));
  const auto deadline = AdmissionControl::Clock::now() + 10s;
  AdmissionControl::Queue queue;
  queue.pending = 20;  // estimated 200 ms: admitted at first
  ASSERT_TRUE(admission.Admit(deadline, "", queue).ok());
  // Events whose real wait was three times the estimate teach the factor.
  for (int i = 0; i < 200; ++i) {
    AdmissionControl::Queue one;
    one.pending = 5;  // estimated 50 ms
    auto t = admission.Admit(deadline, "", one);
    ASSERT_TRUE(t.ok());
    ASSERT_TRUE(admission.Start(*t, t->admitted_at + 150ms).ok());
    admission.Finish(*t, -1.0);
  }
  ShedReason why{};
  EXPECT_FALSE(admission.Admit(deadline, "", queue, &why).ok());  // 200 ms now reads as ~600 ms
  EXPECT_EQ(why, ShedReason::kWouldStartLate);
}

TEST(DeadlineTimer, RunsCallbacksInTimeOrderAndPastOnesAtOnce) {
  DeadlineTimer timer;
  std::mutex mu;
  std::condition_variable cv;
  std::vector<int> order;
  const auto now = DeadlineTimer::Clock::now();
  auto record = [&](int i) {
    return [&, i] {
      std::lock_guard lock(mu);
      order.push_back(i);
      cv.notify_all();
    };
  };
  timer.At(now + 60ms, record(3));
  timer.At(now + 20ms, record(2));
  timer.At(now - 1s, record(1));
  std::unique_lock lock(mu);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return order.size() == 3; }));
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
}

TEST(DeadlineTimer, DropsWhatIsStillPendingWhenDestroyed) {
  std::atomic<int> ran{0};
  {
    DeadlineTimer timer;
    timer.At(DeadlineTimer::Clock::now() + 1h, [&] { ran.fetch_add(1); });
    EXPECT_EQ(timer.pending(), 1u);
  }
  EXPECT_EQ(ran.load(), 0);
}

}  // namespace
}  // namespace locomem::prediction
