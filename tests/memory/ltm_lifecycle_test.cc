// Reinforcement after the 15th access, decay as a pure function of time
// (idempotent maintenance, floors), pruning that spares safety-critical events.
// Runs over SQLite and PostgreSQL (store_under_test.h).
#include <gtest/gtest.h>

#include <cmath>

#include "locomem/memory/ltm_store.h"
#include "store_under_test.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::MakeEvent;
using testing::StoreFixture;

class LtmLifecycleTest : public StoreFixture {};

constexpr double kDay = 86400.0;

LtmQuery Q(double as_of, bool reinforce = true) {
  LtmQuery q;
  q.ns = "n";
  q.text_embedding = Axis(4, 0);
  q.image_embedding = Axis(4, 0);
  q.reinforce = reinforce;
  q.as_of = as_of;
  return q;
}

TEST_F(LtmLifecycleTest, ReinforcementStartsAfterTheFifteenthAccess) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  LtmEvent routine = MakeEvent("n", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 0.0);
  routine.id = "r";
  LtmEvent safety = MakeEvent("n", Axis(4, 0), Axis(4, 0), Mode::kVerticalLadderDown, 0.0);
  safety.id = "s";
  ASSERT_TRUE((*store)->AddBatch({routine, safety}).ok());
  ASSERT_TRUE((*store)->Query(Q(0.0, /*reinforce=*/false)).ok());  // a look does not count
  for (int i = 1; i <= 15; ++i) ASSERT_TRUE((*store)->Query(Q(0.0)).ok());
  EXPECT_EQ((*store)->Get("r")->access_count, 15);
  EXPECT_DOUBLE_EQ((*store)->Get("r")->importance, 0.7);
  EXPECT_DOUBLE_EQ((*store)->Get("s")->importance, 0.7);

  auto hits = (*store)->Query(Q(100.0));  // 16th access, 100 s later
  ASSERT_TRUE(hits.ok());
  auto r = (*store)->Get("r");
  auto s = (*store)->Get("s");
  EXPECT_EQ(r->access_count, 16);
  const double decayed_r = 0.7 * std::exp(-0.03 * 100.0 / kDay);
  const double decayed_s = 0.7 * std::exp(-0.005 * 100.0 / kDay);
  EXPECT_NEAR(r->importance, decayed_r * 1.1, 1e-12);
  EXPECT_NEAR(s->importance, decayed_s * 1.1 * 1.2, 1e-12);
  EXPECT_DOUBLE_EQ(r->last_reinforced, 100.0);
  for (const auto& h : *hits) EXPECT_EQ(h.event.access_count, 16);

  ASSERT_TRUE((*store)->Query(Q(100.0)).ok());  // 17th: capped at 1.0 for the safety event
  EXPECT_DOUBLE_EQ((*store)->Get("s")->importance, 1.0);
  EXPECT_NEAR((*store)->Get("r")->importance, decayed_r * 1.1 * 1.1, 1e-12);
}

TEST_F(LtmLifecycleTest, DecayIsPureAndMaintenanceIsIdempotent) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  LtmEvent e = MakeEvent("n", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 0.0);
  e.id = "r";
  ASSERT_TRUE((*store)->Add(e).ok());

  auto first = (*store)->Maintain(10 * kDay, "");
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->decayed, 1);
  EXPECT_NEAR((*store)->Get("r")->importance, 0.7 * std::exp(-0.3), 1e-12);
  auto again = (*store)->Maintain(10 * kDay, "");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->decayed, 0);
  EXPECT_EQ(again->pruned, 0);
  EXPECT_NEAR((*store)->Get("r")->importance, 0.7 * std::exp(-0.3), 1e-12);
  // Elapsed time counts from the last reinforcement, never re-applied.
  ASSERT_TRUE((*store)->Maintain(20 * kDay, "").ok());
  EXPECT_NEAR((*store)->Get("r")->importance, 0.7 * std::exp(-0.6), 1e-12);
  // The default as_of is the newest event time (0 here): back to the base value.
  ASSERT_TRUE((*store)->Maintain(std::nullopt, "").ok());
  EXPECT_NEAR((*store)->Get("r")->importance, 0.7, 1e-12);
  EXPECT_EQ((*store)->Maintain(std::nullopt, "elsewhere").status().code(), StatusCode::kNotFound);
}

TEST_F(LtmLifecycleTest, FloorsAndPruning) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  auto add = [&](const std::string& id, Mode mode, double importance) {
    LtmEvent e = MakeEvent("n", Axis(4, 0), Axis(4, 0), mode, 0.0);
    e.id = id;
    e.scores.importance = importance;
    ASSERT_TRUE((*store)->Add(e).ok());
  };
  add("routine-weak", Mode::kLevelGround, 0.15);
  add("routine-strong", Mode::kLevelGround, 0.9);
  add("safety-weak", Mode::kStairDescension, 0.05);
  add("relabelled", Mode::kLevelGround, 0.12);
  ASSERT_TRUE((*store)->Label("relabelled", Mode::kLowSpace).ok());  // now safety_critical

  auto m = (*store)->Maintain(10 * kDay, "n");  // 0.15 -> 0.111, 0.12 would be 0.089
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->pruned, 0);
  m = (*store)->Maintain(20 * kDay, "n");  // 0.15 -> 0.082 < 0.1: pruned
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->pruned, 1);
  EXPECT_EQ((*store)->Get("routine-weak").status().code(), StatusCode::kNotFound);

  m = (*store)->Maintain(5000 * kDay, "n");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->pruned, 1);  // routine-strong hit its 0.05 floor, below the 0.1 prune line
  auto safety = (*store)->Get("safety-weak");
  ASSERT_TRUE(safety.ok());
  EXPECT_DOUBLE_EQ(safety->importance, 0.3);  // floor, never pruned
  auto relabelled = (*store)->Get("relabelled");
  ASSERT_TRUE(relabelled.ok());
  EXPECT_DOUBLE_EQ(relabelled->importance, 0.3);
  auto stats = (*store)->Stats("n");
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ((*stats)[0].events, 2);
  EXPECT_EQ((*stats)[0].safety_critical, 2);
}

TEST_F(LtmLifecycleTest, ImportanceStateSurvivesReopen) {
  {
    auto store = Reopen();
    ASSERT_TRUE(store.ok());
    LtmEvent e = MakeEvent("n", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 0.0);
    e.id = "r";
    ASSERT_TRUE((*store)->Add(e).ok());
    for (int i = 0; i < 16; ++i) ASSERT_TRUE((*store)->Query(Q(kDay)).ok());
    ASSERT_TRUE((*store)->Maintain(3 * kDay, "").ok());
  }
  auto store = Reopen();
  ASSERT_TRUE(store.ok());
  const double base = 0.7 * std::exp(-0.03) * 1.1;  // boosted at day 1
  EXPECT_NEAR((*store)->Get("r")->importance, base * std::exp(-0.06), 1e-12);
  auto again = (*store)->Maintain(3 * kDay, "");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->decayed, 0);
}

}  // namespace
}  // namespace locomem::memory
