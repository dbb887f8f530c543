// docs/METHOD.md's formulas, checked against hand-computed numbers: the pure
// functions and the ranking the store produces with them.
#include <gtest/gtest.h>

#include <cmath>

#include "locomem/memory/ltm_config.h"
#include "locomem/memory/ltm_store.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::MakeEvent;
using testing::Tilted;

TEST(LtmScoringTest, FormulasMatchThePaper) {
  const LtmConfig c;
  EXPECT_EQ(CategoryOf(Mode::kStairDescension), LtmCategory::kSafetyCritical);
  EXPECT_EQ(CategoryOf(Mode::kLowSpace), LtmCategory::kSafetyCritical);
  EXPECT_EQ(CategoryOf(Mode::kConstructionLadderDown), LtmCategory::kSafetyCritical);
  EXPECT_EQ(CategoryOf(Mode::kVerticalLadderDown), LtmCategory::kSafetyCritical);
  EXPECT_EQ(CategoryOf(Mode::kVerticalLadderUp), LtmCategory::kRoutine);
  EXPECT_DOUBLE_EQ(BlendSimilarity(1.0, 0.5, 0.4), 0.8);
  Scores s{0.9, 0.2, 0.1, 0.8};
  EXPECT_NEAR(Penalty(c, s, LtmCategory::kRoutine), 0.07, 1e-12);
  EXPECT_NEAR(Penalty(c, s, LtmCategory::kSafetyCritical), 0.049, 1e-12);
  EXPECT_NEAR(Composite(c, 0.8, 0.8, 0.9, 0.07), 0.745, 1e-12);
  EXPECT_NEAR(DecayedImportance(c, LtmCategory::kRoutine, 0.7, 0.0, 10 * 86400.0), 0.7 * std::exp(-0.3),
              1e-12);
  EXPECT_NEAR(DecayedImportance(c, LtmCategory::kSafetyCritical, 0.7, 0.0, 10 * 86400.0),
              0.7 * std::exp(-0.05), 1e-12);
  EXPECT_DOUBLE_EQ(DecayedImportance(c, LtmCategory::kRoutine, 0.7, 0.0, 1000 * 86400.0), 0.05);
  EXPECT_DOUBLE_EQ(DecayedImportance(c, LtmCategory::kSafetyCritical, 0.7, 0.0, 1000 * 86400.0), 0.3);
  EXPECT_DOUBLE_EQ(DecayedImportance(c, LtmCategory::kRoutine, 0.7, 50.0, 10.0), 0.7);  // no negative time
  EXPECT_NEAR(ReinforcedImportance(c, LtmCategory::kRoutine, 0.7), 0.77, 1e-12);
  EXPECT_NEAR(ReinforcedImportance(c, LtmCategory::kSafetyCritical, 0.7), 0.924, 1e-12);
  EXPECT_DOUBLE_EQ(ReinforcedImportance(c, LtmCategory::kSafetyCritical, 0.9), 1.0);
  EXPECT_FALSE(ShouldReinforce(c, 15));
  EXPECT_TRUE(ShouldReinforce(c, 16));
  EXPECT_TRUE(ShouldPrune(c, LtmCategory::kRoutine, 0.099));
  EXPECT_FALSE(ShouldPrune(c, LtmCategory::kRoutine, 0.1));
  EXPECT_FALSE(ShouldPrune(c, LtmCategory::kSafetyCritical, 0.0));
}

TEST(LtmScoringTest, StoreRanksByTheCompositeScore) {
  auto store = LtmStore::Open(":memory:");
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  constexpr int kDim = 4;
  // A: routine, text cos 1, image cos 0.5.
  LtmEvent a =
      MakeEvent("site", Axis(kDim, 0), Tilted(kDim, 1, 2, std::acos(0.5)), Mode::kLevelGround, 100.0);
  a.id = "A";
  a.scores = {0.9, 0.2, 0.1, 0.8};
  // B: safety_critical, text cos 0.6, image cos 1.
  LtmEvent b =
      MakeEvent("site", Tilted(kDim, 0, 2, std::acos(0.6)), Axis(kDim, 1), Mode::kStairDescension, 100.0);
  b.id = "B";
  b.scores = {0.5, 0.5, 0.5, 0.9};
  ASSERT_TRUE((*store)->AddBatch({a, b}).ok());

  LtmQuery q;
  q.ns = "site";
  q.text_embedding = Axis(kDim, 0);
  q.image_embedding = Axis(kDim, 1);
  q.discrepancy = 0.4;
  q.reinforce = false;
  auto hits = (*store)->Query(q);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_EQ(hits->size(), 2U);
  const LtmHit& h0 = (*hits)[0];
  EXPECT_EQ(h0.event.id, "A");
  EXPECT_NEAR(h0.text_similarity, 1.0, 1e-6);
  EXPECT_NEAR(h0.image_similarity, 0.5, 1e-6);
  EXPECT_NEAR(h0.similarity, 0.8, 1e-6);
  EXPECT_NEAR(h0.penalty, 0.07, 1e-9);
  // 0.65*0.8 + 0.2*0.8 + 0.15*0.9 - 0.07
  EXPECT_NEAR(h0.composite, 0.745, 1e-6);
  const LtmHit& h1 = (*hits)[1];
  EXPECT_EQ(h1.event.id, "B");
  EXPECT_NEAR(h1.similarity, 0.76, 1e-6);
  EXPECT_NEAR(h1.penalty, (0.3 * 0.5 + 0.2 * 0.5) * 0.7, 1e-9);
  // 0.65*0.76 + 0.2*0.9 + 0.15*0.5 - 0.175
  EXPECT_NEAR(h1.composite, 0.574, 1e-6);
  EXPECT_TRUE(h1.event.text_embedding.empty());  // hits carry no embeddings
}

TEST(LtmScoringTest, CandidateMissingFromOneCollectionScoresZeroThere) {
  LtmConfig cfg;
  cfg.candidate_multiplier = 1;  // 3 candidates per collection with top_k 3
  auto store = LtmStore::Open(":memory:", cfg);
  ASSERT_TRUE(store.ok());
  constexpr int kDim = 8;
  std::vector<LtmEvent> events;
  auto add = [&](const std::string& id, std::vector<float> t, std::vector<float> i) {
    LtmEvent e = MakeEvent("n", std::move(t), std::move(i));
    e.id = id;
    events.push_back(std::move(e));
  };
  add("E1", Tilted(kDim, 0, 2, std::acos(0.99)), Tilted(kDim, 1, 3, std::acos(0.5)));
  add("E2", Tilted(kDim, 0, 2, std::acos(0.98)), Axis(kDim, 4));
  add("E3", Tilted(kDim, 0, 2, std::acos(0.97)), Axis(kDim, 4));
  add("E5", Axis(kDim, 4), Tilted(kDim, 1, 3, std::acos(0.9)));
  add("E6", Axis(kDim, 4), Tilted(kDim, 1, 3, std::acos(0.8)));
  add("E7", Axis(kDim, 4), Tilted(kDim, 1, 3, std::acos(0.7)));
  ASSERT_TRUE((*store)->AddBatch(events).ok());
  LtmQuery q;
  q.ns = "n";
  q.text_embedding = Axis(kDim, 0);
  q.image_embedding = Axis(kDim, 1);
  q.discrepancy = 0.0;
  q.top_k = 3;
  q.reinforce = false;
  auto hits = (*store)->Query(q);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 3U);
  EXPECT_EQ((*hits)[0].event.id, "E1");
  EXPECT_NEAR((*hits)[0].text_similarity, 0.99, 1e-5);
  EXPECT_EQ((*hits)[0].image_similarity, 0.0);  // its true cosine is 0.5, but it was not an image candidate
}

}  // namespace
}  // namespace locomem::memory
