// services/common: proto <-> domain round trips.
#include <gtest/gtest.h>

#include "locomem/service/convert.h"
#include "test_util.h"

namespace locomem::service {
namespace {

TEST(ConvertTest, LtmEventRoundTrip) {
  LtmEvent e = memory::testing::MakeEvent("site", {1, 2, 3}, {4, 5}, Mode::kStairDescension, 12.5);
  e.id = "ev-1";
  e.confirmed_mode = Mode::kStairAscension;
  e.category = LtmCategory::kSafetyCritical;
  e.access_count = 3;
  e.session_id = "w1";
  v1::LtmEvent p;
  ToProto(e, &p);
  EXPECT_EQ(p.mode(), v1::STAIR_DESCENSION);
  EXPECT_EQ(p.category(), v1::SAFETY_CRITICAL);
  auto back = FromProto(p);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->id, "ev-1");
  EXPECT_EQ(back->ns, "site");
  EXPECT_EQ(back->text_embedding, e.text_embedding);
  EXPECT_EQ(back->image_embedding, e.image_embedding);
  EXPECT_EQ(back->confirmed_mode, Mode::kStairAscension);
  EXPECT_EQ(back->access_count, 3);
  EXPECT_DOUBLE_EQ(back->scores.confidence, 0.8);
  v1::LtmEvent no_emb;
  ToProto(e, &no_emb, /*with_embeddings=*/false);
  EXPECT_EQ(no_emb.text_embedding_size(), 0);

  p.set_mode(v1::LOCOMOTION_MODE_UNSPECIFIED);
  EXPECT_EQ(FromProto(p).status().code(), StatusCode::kInvalidArgument);
  p.set_mode(static_cast<v1::LocomotionMode>(42));
  EXPECT_EQ(FromProto(p).status().code(), StatusCode::kInvalidArgument);
  p.set_mode(v1::SITTING_DOWN);
  p.clear_scores();
  EXPECT_DOUBLE_EQ(FromProto(p)->scores.importance, 0.7);  // domain default when absent
}

TEST(ConvertTest, PerceptionAndStmRoundTrip) {
  Perception p;
  p.mode = Mode::kSteppingOverPipe;
  p.secondary_objects = {"pipe", "cone"};
  p.mode_probabilities = std::vector<double>(12, 1.0 / 12);
  p.short_summary = "stepping over a pipe";
  v1::Perception pp;
  ToProto(p, &pp);
  EXPECT_EQ(pp.mode_name(), "Stepping over Pipe");
  auto back = FromProto(pp);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->mode, Mode::kSteppingOverPipe);
  EXPECT_EQ(back->secondary_objects.size(), 2U);
  EXPECT_EQ(back->mode_probabilities.size(), 12U);
  pp.set_mode(v1::LOCOMOTION_MODE_UNSPECIFIED);
  pp.set_mode_name("Stair Ascension");  // REST users may send only the name
  EXPECT_EQ(FromProto(pp)->mode, Mode::kStairAscension);

  StmContext c;
  c.entries.push_back(memory::testing::MakeEntry(3.0, Mode::kSittingDown));
  c.lines.push_back("At 3.000s: ...");
  v1::GetStmContextResponse cp;
  ToProto(c, &cp);
  auto cb = FromProto(cp);
  ASSERT_TRUE(cb.ok());
  EXPECT_EQ(cb->entries[0].mode, Mode::kSittingDown);
  EXPECT_EQ(cb->lines[0], "At 3.000s: ...");

  LtmQuery q;
  q.ns = "n";
  q.text_embedding = {1, 0};
  q.image_embedding = {0, 1};
  q.discrepancy = 0.3;
  q.reinforce = false;
  q.as_of = 9.0;
  v1::QueryLtmRequest qp;
  ToProto(q, &qp);
  LtmQuery qb = FromProto(qp);
  EXPECT_EQ(qb.ns, "n");
  EXPECT_FALSE(qb.reinforce);
  EXPECT_DOUBLE_EQ(qb.as_of, 9.0);
  EXPECT_EQ(qb.top_k, 5);
}

}  // namespace
}  // namespace locomem::service
