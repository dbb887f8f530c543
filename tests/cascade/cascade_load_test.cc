// The cascade's memory semantics (one STM/LTM record per event, the final
// one) and load control (queue shedding, budget, policy) with real memory.
#include <gtest/gtest.h>

#include "cascade_fixture.h"

namespace locomem::agent::cascade::testing {
namespace {

TEST(CascadeMemoryTest, TheRevisionArrivingInTimeIsTheOnlyRecordAndLaterEventsSeeIt) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.commit = CommitPolicy::kMaxRevisionAge;
  cc.max_revision_age = 30000ms;  // the next event waits for the revision
  CascadeRig rig(cc);
  rig.LlmAnswers("Stair Ascension", 500ms);
  Recorder rec;
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_NE(a->result.final.mode, Mode::kStairAscension)
      << "the local answer must differ from the LLM's here";
  auto b = rig.cascade->Predict(CascadeRig::Ev("w1", 20, "I'm going up the stairs."), {}, rec.Listener());
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_TRUE(rig.cascade->WaitIdle(60s));

  const auto r1 = rec.RevisionOf(a->result.event_id);
  ASSERT_TRUE(r1.has_value());
  EXPECT_TRUE(r1->from_llm);
  EXPECT_TRUE(r1->remembered);
  EXPECT_TRUE(r1->mode_changed);
  EXPECT_FALSE(r1->agreed);
  EXPECT_EQ(r1->provisional_mode, a->result.final.mode);

  auto stm = rig.memory->GetStmContext("w1", std::nullopt);
  ASSERT_TRUE(stm.ok());
  ASSERT_EQ(stm->entries.size(), 2u);           // one record per event
  const StmEntry& first = stm->entries.back();  // newest first
  EXPECT_EQ(first.event_id, a->result.event_id);
  EXPECT_EQ(first.mode, Mode::kStairAscension);  // the revision, not the provisional answer
  EXPECT_NE(stm->entries.front().event_id, first.event_id);
  // The second event was predicted with the revised STM.
  const auto r2 = rec.RevisionOf(b->result.event_id);
  ASSERT_TRUE(r2.has_value());
  EXPECT_EQ(b->result.guard.previous_mode, Mode::kStairAscension);

  auto ltm = rig.memory->GetLtmEvent(a->result.event_id);
  ASSERT_TRUE(ltm.ok()) << ltm.status().ToString();
  EXPECT_EQ(ltm->mode, Mode::kStairAscension);
  auto stats = rig.memory->GetLtmStats("");
  ASSERT_TRUE(stats.ok());
  std::int64_t events = 0;
  for (const auto& ns : *stats) events += ns.events;
  EXPECT_EQ(events, 2);
}

TEST(CascadeMemoryTest, ALateRevisionIsDeliveredButMemoryKeepsTheProvisionalAnswer) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.commit = CommitPolicy::kBeforeNextEvent;
  CascadeRig rig(cc);
  rig.LlmAnswers("Stair Ascension", 1500ms);
  Recorder rec;
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(a.ok());
  ASSERT_NE(a->result.final.mode, Mode::kStairAscension);
  // The next event comes before the slow revision: event 1's record is final now.
  auto b = rig.cascade->Predict(CascadeRig::Ev("w1", 11, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->result.guard.previous_mode, a->result.final.mode);
  ASSERT_TRUE(rig.cascade->WaitIdle(60s));
  const auto r1 = rec.RevisionOf(a->result.event_id);
  ASSERT_TRUE(r1.has_value());
  EXPECT_TRUE(r1->from_llm);
  EXPECT_FALSE(r1->remembered);
  EXPECT_NE(r1->note.find("memory keeps the provisional answer"), std::string::npos) << r1->note;
  // Event 2's revision came with no next event: it is remembered.
  const auto r2 = rec.RevisionOf(b->result.event_id);
  ASSERT_TRUE(r2.has_value());
  EXPECT_TRUE(r2->remembered);

  auto stm = rig.memory->GetStmContext("w1", std::nullopt);
  ASSERT_TRUE(stm.ok());
  ASSERT_EQ(stm->entries.size(), 2u);
  EXPECT_EQ(stm->entries.back().event_id, a->result.event_id);
  EXPECT_EQ(stm->entries.back().mode, a->result.final.mode);
  EXPECT_EQ(stm->entries.front().mode, r2->result.final.mode);
  const auto s = rig.cascade->stats();
  EXPECT_EQ(s.late, 1);
  EXPECT_EQ(s.remembered, 1);
}

TEST(CascadeLoadTest, AFullQueueShedsRoutineEventsBeforeSafetyCriticalOnes) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.max_concurrent_llm = 1;
  cc.max_queue = 1;
  CascadeRig rig(cc);
  rig.LlmAnswers("Level-Ground Navigation", 1500ms);
  Recorder rec;
  // s1 occupies the only LLM worker.
  auto running = rig.cascade->Predict(CascadeRig::Ev("s1", 1, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(running.ok());
  ASSERT_TRUE(rig.server.WaitForRequests(1, 30s));
  // s2 (routine) waits in the queue.
  auto routine = rig.cascade->Predict(CascadeRig::Ev("s2", 1, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(routine.ok());
  ASSERT_FALSE(routine->safety_critical);
  EXPECT_TRUE(routine->revision_pending);
  // s3 (safety-critical) finds the queue full and evicts s2.
  auto critical = rig.cascade->Predict(CascadeRig::Ev("s3", 1, "I'm climbing down the construction ladder."),
                                       {}, rec.Listener());
  ASSERT_TRUE(critical.ok());
  ASSERT_TRUE(critical->safety_critical) << ModeName(critical->result.final.mode);
  EXPECT_TRUE(critical->revision_pending);
  const auto shed = rec.RevisionOf(routine->result.event_id);
  ASSERT_TRUE(shed.has_value());
  EXPECT_FALSE(shed->from_llm);
  EXPECT_EQ(shed->skip, SkipReason::kQueueFull);
  // s4 (routine) finds the queue full of safety-critical work: skipped at once.
  auto refused = rig.cascade->Predict(CascadeRig::Ev("s4", 1, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(refused.ok());
  EXPECT_FALSE(refused->revision_pending);
  EXPECT_EQ(refused->skip, SkipReason::kQueueFull);

  ASSERT_TRUE(rig.cascade->WaitIdle(60s));
  const auto kept = rec.RevisionOf(critical->result.event_id);
  ASSERT_TRUE(kept.has_value());
  EXPECT_TRUE(kept->from_llm) << kept->note;
  EXPECT_EQ(rig.server.request_count(), 2u);
  EXPECT_EQ(rig.cascade->stats().skipped(SkipReason::kQueueFull), 2);
  // Every event still has exactly its one (local) record.
  for (const std::string s : {"s1", "s2", "s3", "s4"}) {
    auto stm = rig.memory->GetStmContext(s, std::nullopt);
    ASSERT_TRUE(stm.ok());
    EXPECT_EQ(stm->entries.size(), 1u) << s;
  }
}

TEST(CascadeLoadTest, TheDailyBudgetStopsLlmCalls) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.daily_token_budget = 150;  // one call of the fake server costs 200
  CascadeRig rig(cc);
  rig.LlmAnswers("Level-Ground Navigation", 0ms);
  Recorder rec;
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 1, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->revision_pending);
  ASSERT_TRUE(rig.cascade->WaitIdle(30s));
  for (int i = 0; i < 3; ++i) {
    auto b = rig.cascade->Predict(CascadeRig::Ev("w1", 2.0 + i, "I'm walking forward."), {}, rec.Listener());
    ASSERT_TRUE(b.ok());
    EXPECT_FALSE(b->revision_pending);
    EXPECT_EQ(b->skip, SkipReason::kBudget);
  }
  ASSERT_TRUE(rig.cascade->WaitIdle(30s));
  EXPECT_EQ(rig.server.request_count(), 1u);
  const auto s = rig.cascade->stats();
  EXPECT_EQ(s.tokens_today, 200);
  EXPECT_EQ(s.skipped(SkipReason::kBudget), 3);
  EXPECT_EQ(rig.cascade->session_tokens("w1"), 200);
  rig.cascade->EndSession("w1");
  EXPECT_EQ(rig.cascade->session_tokens("w1"), 0);
}

TEST(CascadeLoadTest, SafetyModesOnlyAsksTheLlmForSafetyCriticalEventsOnly) {
  CascadeRig rig(Config(LlmPolicy::kSafetyModesOnly));
  rig.LlmAnswers("Construction Ladder Down Climbing", 0ms);
  auto routine = rig.cascade->Predict(CascadeRig::Ev("w1", 1, "I'm walking forward."));
  ASSERT_TRUE(routine.ok());
  EXPECT_FALSE(routine->revision_pending);
  EXPECT_EQ(routine->skip, SkipReason::kPolicy);
  auto critical = rig.cascade->Predict(CascadeRig::Ev("w2", 1, "I'm climbing down the construction ladder."));
  ASSERT_TRUE(critical.ok());
  EXPECT_TRUE(critical->revision_pending);
  ASSERT_TRUE(rig.cascade->WaitIdle(30s));
  EXPECT_EQ(rig.server.request_count(), 1u);
}

TEST(CascadeConfigTest, ParsesAndRejectsUnknownKeys) {
  CascadeConfig c;
  ASSERT_TRUE(
      ReadCascadeConfig(YAML::Load("{policy: safety_modes_only, commit: max_revision_age, "
                                   "max_revision_age_ms: 800, max_queue: 3, daily_token_budget: 9000}"),
                        c)
          .ok());
  EXPECT_EQ(c.policy, LlmPolicy::kSafetyModesOnly);
  EXPECT_EQ(c.commit, CommitPolicy::kMaxRevisionAge);
  EXPECT_EQ(c.max_revision_age.count(), 800);
  EXPECT_EQ(c.max_queue, 3);
  EXPECT_EQ(c.daily_token_budget, 9000);
  const Status bad = ReadCascadeConfig(YAML::Load("{polcy: always}"), c);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("cascade.polcy"), std::string::npos);
  EXPECT_FALSE(ReadCascadeConfig(YAML::Load("{policy: sometimes}"), c).ok());
  EXPECT_FALSE(ReadCascadeConfig(YAML::Load("{max_concurrent_llm: 0}"), c).ok());
  auto agent = ParseAgentConfig("backend: cascade\ncascade: {policy: always}\n");
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  EXPECT_EQ(agent->backend, BackendKind::kCascade);
  EXPECT_EQ(agent->cascade.policy, LlmPolicy::kAlways);
  EXPECT_EQ(MakePerceptionBackend(BackendKind::kCascade, *agent).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace locomem::agent::cascade::testing
