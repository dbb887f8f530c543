// The cascade's decision records (docs/DECISIONS.md): the record is written
// when the event is committed to memory; its outcome is the local answer
// given first and the remembered LLM answer is its revision, with a time.
#include <gtest/gtest.h>

#include "cascade_fixture.h"
#include "locomem/memory/decision_log.h"

namespace locomem::agent::cascade::testing {
namespace {

TEST(CascadeDecisionsTest, TheRecordHoldsTheFirstAnswerAndTheRevisionWithItsTime) {
  CascadeRig rig(Config(LlmPolicy::kAlways));
  rig.LlmAnswers("Stair Ascension", 0ms);
  RequestOptions opts;
  opts.decisions = memory::MakeLtmDecisionRecorder(rig.memory->ltm());
  opts.decision_context.principal = "gateway-a";
  Recorder rec;
  auto a = rig.cascade->Predict(CascadeRig::Ev("w1", 10.0, "I'm walking forward."), opts, rec.Listener());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(a->revision_pending);
  ASSERT_TRUE(rec.WaitForRevisions(1, 60s));
  ASSERT_TRUE(rig.cascade->WaitIdle(30s));

  auto log = memory::OpenSqliteDecisionLog(rig.dir.file("memory.sqlite"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto r = (*log)->Get("default", a->result.event_id);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->final_mode, a->result.final.mode);
  EXPECT_EQ(r->backend, "local");
  EXPECT_EQ(r->principal, "gateway-a");
  ASSERT_EQ(r->revisions.size(), 1u);
  EXPECT_EQ(r->revisions[0].mode, Mode::kStairAscension);
  EXPECT_EQ(r->revisions[0].backend, "openai");
  EXPECT_GE(r->revisions[0].at, r->answered_at);
  EXPECT_EQ((*log)->Verify("")->records, 1);
}

}  // namespace
}  // namespace locomem::agent::cascade::testing
