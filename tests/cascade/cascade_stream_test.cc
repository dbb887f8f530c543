// The cascade at agent level with a slow or failing LLM: provisional answers
// come at once, revisions later and in order per session; unary calls with
// and without waiting; deadline expiry falls back to the local answer.
#include <gtest/gtest.h>

#include "cascade_fixture.h"

namespace locomem::agent::cascade::testing {
namespace {

TEST(CascadeStreamTest, ProvisionalArrivesBeforeTheSlowLlmAndRevisionsFollowInOrder) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.max_concurrent_llm = 2;
  CascadeRig rig(cc);
  const auto llm_delay = 2000ms;
  rig.LlmAnswers("Stair Ascension", llm_delay);
  Recorder rec;
  const std::vector<std::string> commands = {"I'm walking forward.", "I'm going up the stairs.",
                                             "I'm walking forward again."};
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10.0 + 5.0 * i, commands[i]), {}, rec.Listener());
    const auto took = std::chrono::steady_clock::now() - t0;
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    EXPECT_TRUE(a->revision_pending);
    EXPECT_EQ(a->result.backend, "local");
    // The contract: the provisional answer does not wait for the slow LLM.
    EXPECT_LT(took, llm_delay);
    EXPECT_FALSE(rec.RevisionOf(a->result.event_id).has_value());
    ids.push_back(a->result.event_id);
  }
  ASSERT_TRUE(rec.WaitForRevisions(3, 60s));
  ASSERT_TRUE(rig.cascade->WaitIdle(30s));
  const auto log = rec.log();
  ASSERT_EQ(log.size(), 6u);
  // Per event: provisional before revision; revisions in event order.
  std::vector<std::string> revision_order;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!log[i].rev) continue;
    revision_order.push_back(log[i].event_id);
    bool provisional_before = false;
    for (std::size_t j = 0; j < i; ++j)
      if (log[j].event_id == log[i].event_id && log[j].provisional) provisional_before = true;
    EXPECT_TRUE(provisional_before) << log[i].event_id;
    EXPECT_EQ(log[i].revision, 1u);
    EXPECT_TRUE(log[i].rev->from_llm) << log[i].rev->note;
    EXPECT_EQ(log[i].rev->result.backend, "openai");
    EXPECT_GT(log[i].rev->tokens, 0);
    EXPECT_FALSE(log[i].rev->note.empty());
  }
  EXPECT_EQ(revision_order, ids);
  const CascadeStats s = rig.cascade->stats();
  EXPECT_EQ(s.events, 3);
  EXPECT_EQ(s.revisions, 3);
  EXPECT_EQ(s.tokens_total, 3 * 200);
  EXPECT_EQ(rig.cascade->session_tokens("w1"), 3 * 200);
}

TEST(CascadeStreamTest, SessionsAreOrderedIndependently) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.max_concurrent_llm = 3;
  CascadeRig rig(cc);
  rig.LlmAnswers("Level-Ground Navigation", 300ms);
  Recorder rec;
  std::map<std::string, std::vector<std::string>> ids;
  for (int i = 0; i < 3; ++i) {
    for (const std::string s : {"a", "b"}) {
      auto r = rig.cascade->Predict(CascadeRig::Ev(s, 1.0 + i, "I'm walking forward."), {}, rec.Listener());
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      ids[s].push_back(r->result.event_id);
    }
  }
  ASSERT_TRUE(rec.WaitForRevisions(6, 60s));
  std::map<std::string, std::vector<std::string>> order;
  for (const auto& d : rec.log())
    if (d.rev) order[d.session_id].push_back(d.event_id);
  EXPECT_EQ(order, ids);
}

TEST(CascadeStreamTest, UnaryReturnsLocalAtOnceOrWaitsForTheLlm) {
  CascadeRig rig(Config(LlmPolicy::kAlways));
  rig.LlmAnswers("Stair Ascension", 300ms);
  // Without waiting: the local answer, the LLM behind it.
  auto now = rig.cascade->PredictUnary(CascadeRig::Ev("w1", 10, "I'm walking forward."), {}, false);
  ASSERT_TRUE(now.ok()) << now.status().ToString();
  EXPECT_EQ(now->revision, 0u);
  EXPECT_EQ(now->result.backend, "local");
  EXPECT_TRUE(now->revision_pending);
  // Waiting with a generous deadline: the LLM's revision.
  RequestOptions o;
  o.deadline = std::chrono::steady_clock::now() + 30s;
  auto waited = rig.cascade->PredictUnary(CascadeRig::Ev("w1", 20, "I'm walking forward."), o, true);
  ASSERT_TRUE(waited.ok()) << waited.status().ToString();
  EXPECT_EQ(waited->revision, 1u);
  EXPECT_EQ(waited->result.backend, "openai");
  EXPECT_EQ(waited->result.initial.mode, Mode::kStairAscension);
  EXPECT_NE(waited->revision_note.find("LLM (openai"), std::string::npos) << waited->revision_note;
  EXPECT_TRUE(rig.cascade->WaitIdle(30s));
}

TEST(CascadeStreamTest, UnaryDeadlineExpiryFallsBackToTheLocalAnswer) {
  CascadeRig rig(Config(LlmPolicy::kAlways));
  rig.LlmAnswers("Stair Ascension", 3000ms);
  RequestOptions o;
  o.deadline = std::chrono::steady_clock::now() + 400ms;
  auto r = rig.cascade->PredictUnary(CascadeRig::Ev("w1", 10, "I'm walking forward."), o, true);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->revision, 0u);
  EXPECT_EQ(r->result.backend, "local");
  EXPECT_TRUE(r->revision_pending);
  EXPECT_NE(r->result.fallback_reason.find("did not arrive before the caller's deadline"), std::string::npos);
}

TEST(CascadeStreamTest, AnExpiredLlmDeadlineResolvesWithTheLocalAnswer) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.llm_deadline = 300ms;
  CascadeRig rig(cc);
  rig.LlmAnswers("Stair Ascension", 5000ms);
  Recorder rec;
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(rec.WaitForRevisions(1, 30s));
  const auto r = rec.RevisionOf(a->result.event_id);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->from_llm);
  EXPECT_EQ(r->skip, SkipReason::kDeadline);
  EXPECT_EQ(r->result.final.mode, a->result.final.mode);
  EXPECT_FALSE(r->mode_changed);
  EXPECT_EQ(rig.cascade->stats().skipped(SkipReason::kDeadline), 1);
}

TEST(CascadeStreamTest, FailingLlmFallsBackAndOpensTheCircuit) {
  CascadeConfig cc = Config(LlmPolicy::kAlways);
  cc.circuit_failures = 2;
  cc.circuit_open_for = 60000ms;
  CascadeRig rig(cc);
  rig.server.SetDefault(FakeOpenAiServer::Error(500, "model overloaded"));
  Recorder rec;
  for (int i = 0; i < 2; ++i) {
    auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10.0 + i, "I'm walking forward."), {}, rec.Listener());
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(rec.WaitForRevisions(static_cast<std::size_t>(i + 1), 30s));
    const auto r = rec.RevisionOf(a->result.event_id);
    ASSERT_TRUE(r.has_value());
    EXPECT_FALSE(r->from_llm);
    EXPECT_EQ(r->skip, SkipReason::kLlmError);
    EXPECT_NE(r->note.find("the local answer"), std::string::npos) << r->note;
  }
  auto third = rig.cascade->Predict(CascadeRig::Ev("w1", 12, "I'm walking forward."), {}, rec.Listener());
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(third->revision_pending);
  EXPECT_EQ(third->skip, SkipReason::kCircuitOpen);
  EXPECT_EQ(rig.server.request_count(), 2u);
  const auto s = rig.cascade->stats();
  EXPECT_EQ(s.skipped(SkipReason::kLlmError), 2);
  EXPECT_EQ(s.skipped(SkipReason::kCircuitOpen), 1);
}

TEST(CascadeStreamTest, WithoutAnLlmEveryEventIsLocalOnly) {
  CascadeRig rig(Config(LlmPolicy::kAlways), Condition::kStmLtm, /*with_llm=*/false);
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10, "I'm walking forward."));
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a->revision_pending);
  EXPECT_EQ(a->skip, SkipReason::kNoLlm);
  auto stm = rig.memory->GetStmContext("w1", std::nullopt);
  ASSERT_TRUE(stm.ok());
  EXPECT_EQ(stm->entries.size(), 1u);
}

}  // namespace
}  // namespace locomem::agent::cascade::testing
