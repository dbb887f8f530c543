// The decision budget counts what the wearer waits: an event that cannot
// start in time hears so when its latest start passes, not when its turn
// finally comes; a live event that arrived later than its session's recent
// events has that much less of its budget, while a glasses clock that is
// merely off by a constant costs nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "hostile_fixture.h"
#include "support/fake_openai_server.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

TEST(Budget, AnEventThatCannotStartInTimeHearsSoAtItsLatestStartNotAtItsTurn) {
  // Both workers (the launch gives 2) are held by events whose LLM answers
  // slowly (and then fails, so the local backend answers them).
  FakeOpenAiServer llm;
  FakeReply slow = FakeOpenAiServer::Error(500, "the fake LLM is slow and down");
  slow.delay = 1500ms;
  llm.SetDefault(slow);
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 150";
  o.prediction_yaml = "agent:\n  backend: openai\n  llm:\n    base_url: " + llm.base_url() +
                      "\n    model: fake-4o\n    max_attempts: 1\n  fallback:\n    circuit_failures: 1000\n";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);

  std::atomic<int> answers{0};
  std::vector<int> held_answered_as(2, -1);
  std::vector<grpc::Status> held_status(2);
  std::vector<std::thread> held;
  for (int i = 0; i < 2; ++i) {
    held.emplace_back([&, i] {
      held_status[static_cast<std::size_t>(i)] =
          d->Predict(Caller::kSiteA, SmallEvent("site-a-budget-held-" + std::to_string(i), "site-a"));
      held_answered_as[static_cast<std::size_t>(i)] = answers.fetch_add(1);
    });
  }
  if (!llm.WaitForRequests(2, 10s)) {
    for (auto& t : held) t.join();
    FAIL() << "the first events never reached the LLM: " << held_status[0].error_message() << " / "
           << held_status[1].error_message();
  }
  // Admitted (two events ahead, a few ms by the estimate), then stuck behind them.
  const grpc::Status waiting = d->Predict(Caller::kSiteB, SmallEvent("site-b-budget-waiting", "site-b"));
  const int waiting_answered_as = answers.fetch_add(1);
  for (auto& t : held) t.join();

  for (const grpc::Status& s : held_status) EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(waiting.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << waiting.error_message();
  EXPECT_NE(waiting.error_message().find("could not start within its decision budget"), std::string::npos)
      << waiting.error_message();
  // The "no" came while the events ahead of it still ran.
  EXPECT_EQ(waiting_answered_as, 0);
  EXPECT_EQ(d->Metric("locomem_events_shed_total{reason=\"started_late\"}").value_or(0), 1);
  // It was never run: nothing of it is in memory.
  EXPECT_EQ(d->StmSessions().count("site-b-budget-waiting"), 0u);
}

// One on-time event of a session, then one captured 10 ms after it that
// reaches the server 600 ms later: it waited somewhere upstream for longer
// than a 200 ms budget. Returns the late event's status.
grpc::Status AnEventThatArrivesLate(Deployment& d, const std::string& session) {
  const v1::PredictRequest first = SmallEvent(session, "site-a");
  const grpc::Status on_time = d.Predict(Caller::kSiteA, first);
  EXPECT_TRUE(on_time.ok()) << on_time.error_message();
  std::this_thread::sleep_for(600ms);
  v1::PredictRequest late = SmallEvent(session, "site-a");
  late.set_timestamp(first.timestamp() + 0.010);
  return d.Predict(Caller::kSiteA, late);
}

TEST(Budget, ALiveEventThatArrivesLateHasThatMuchLessOfItsBudget) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 200";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const grpc::Status shed = AnEventThatArrivesLate(*d, "site-a-late");
  EXPECT_EQ(shed.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << shed.error_message();
  EXPECT_NE(shed.error_message().find("later than its session's recent events"), std::string::npos)
      << shed.error_message();
  EXPECT_NE(shed.error_message().find("server.decision_budget_ms"), std::string::npos)
      << shed.error_message();
  // The session's next event, on time, is answered.
  EXPECT_TRUE(d->Predict(Caller::kSiteA, SmallEvent("site-a-late", "site-a")).ok());
  // Glasses whose clock runs 5 s behind: every event looks 5 s old, none is late.
  for (int i = 0; i < 3; ++i) {
    const grpc::Status s = d->Predict(Caller::kSiteA, SmallEvent("site-a-skewed", "site-a", -5.0));
    EXPECT_TRUE(s.ok()) << i << ": " << s.error_message();
  }
}

TEST(Budget, WithTheBudgetFromArrivalALateEventIsAnswered) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 200\ndecision_budget_from_capture: false";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const grpc::Status answered = AnEventThatArrivesLate(*d, "site-a-late");
  EXPECT_TRUE(answered.ok()) << answered.error_message();
}

}  // namespace
}  // namespace locomem::testing
