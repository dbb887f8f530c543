// LtmStore: validation, namespaces and dimensions, batches, labels,
// deletion, persistence across reopen. Runs over SQLite and PostgreSQL
// (store_under_test.h).
#include "locomem/memory/ltm_store.h"

#include <gtest/gtest.h>

#include "store_under_test.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::MakeEvent;
using testing::QueryAlong;
using testing::StoreFixture;

class LtmStoreTest : public StoreFixture {};

TEST_F(LtmStoreTest, RejectsInvalidEventsAndStoresNothing) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  LtmEvent bad = MakeEvent("n", Axis(4, 0), Axis(4, 1));
  bad.scores.confidence = 1.5;
  EXPECT_EQ((*store)->Add(bad).status().code(), StatusCode::kInvalidArgument);
  bad = MakeEvent("n", std::vector<float>(4, 0.0F), Axis(4, 1));
  auto r = (*store)->Add(bad);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("zero norm"), std::string::npos) << r.status().message();
  bad = MakeEvent("n", {}, Axis(4, 1));
  EXPECT_EQ((*store)->Add(bad).status().code(), StatusCode::kInvalidArgument);
  bad = MakeEvent("n", Axis(4, 0), Axis(4, 1));
  bad.mode = static_cast<Mode>(0);
  EXPECT_EQ((*store)->Add(bad).status().code(), StatusCode::kInvalidArgument);
  bad = MakeEvent("n", Axis(4, 0), Axis(4, 1));
  bad.text_embedding[1] = std::nanf("");
  EXPECT_EQ((*store)->Add(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE((*store)->Namespaces().empty());
}

TEST_F(LtmStoreTest, DimensionIsFixedByTheFirstEventPerNamespace) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->Add(MakeEvent("a", Axis(4, 0), Axis(4, 1))).ok());
  auto r = (*store)->Add(MakeEvent("a", Axis(8, 0), Axis(8, 1)));
  ASSERT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("namespace 'a'"), std::string::npos) << r.status().message();
  auto q = (*store)->Query(QueryAlong("a", 8, 0));
  EXPECT_EQ(q.status().code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE((*store)->Add(MakeEvent("b", Axis(8, 0), Axis(8, 1))).ok());  // other namespace, other dim
  auto stats = (*store)->Stats("");
  ASSERT_TRUE(stats.ok());
  ASSERT_EQ(stats->size(), 2U);
  EXPECT_EQ((*stats)[0].dimension, 4);
  EXPECT_EQ((*stats)[1].dimension, 8);
}

TEST_F(LtmStoreTest, QueriesNeverCrossNamespaces) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->Add(MakeEvent("site-a", Axis(4, 0), Axis(4, 0))).ok());
  ASSERT_TRUE((*store)->Add(MakeEvent("site-b", Axis(4, 0), Axis(4, 0))).ok());
  ASSERT_TRUE((*store)->Add(MakeEvent("site-b", Axis(4, 1), Axis(4, 1))).ok());
  auto a = (*store)->Query(QueryAlong("site-a", 4, 0));
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 1U);
  EXPECT_EQ((*a)[0].event.ns, "site-a");
  auto b = (*store)->Query(QueryAlong("site-b", 4, 0));
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 2U);
  for (const auto& h : *b) EXPECT_EQ(h.event.ns, "site-b");
  auto none = (*store)->Query(QueryAlong("site-c", 4, 0));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST_F(LtmStoreTest, BatchIsAllOrNothing) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  LtmEvent ok1 = MakeEvent("n", Axis(4, 0), Axis(4, 1));
  ok1.id = "x1";
  LtmEvent dup = ok1;  // same id within the batch
  EXPECT_EQ((*store)->AddBatch({ok1, dup}).status().code(), StatusCode::kAlreadyExists);
  LtmEvent wrong_dim = MakeEvent("n", Axis(5, 0), Axis(4, 1));
  EXPECT_EQ((*store)->AddBatch({ok1, wrong_dim}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE((*store)->Namespaces().empty());
  EXPECT_EQ((*store)->Get("x1").status().code(), StatusCode::kNotFound);
  auto ids = (*store)->AddBatch({ok1, MakeEvent("n", Axis(4, 2), Axis(4, 3))});
  ASSERT_TRUE(ids.ok());
  ASSERT_EQ(ids->size(), 2U);
  EXPECT_EQ((*ids)[0], "x1");
  EXPECT_FALSE((*ids)[1].empty());
  EXPECT_EQ((*store)->Add(ok1).status().code(), StatusCode::kAlreadyExists);
}

TEST_F(LtmStoreTest, LabelDeleteAndGet) {
  auto store = Scratch();
  ASSERT_TRUE(store.ok());
  auto id = (*store)->Add(MakeEvent("n", Axis(4, 0), Axis(4, 1), Mode::kLevelGround, 5.0));
  ASSERT_TRUE(id.ok());
  auto got = (*store)->Get(*id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->text_embedding, Axis(4, 0));
  EXPECT_EQ(got->image_embedding, Axis(4, 1));
  EXPECT_EQ(got->category, LtmCategory::kRoutine);
  EXPECT_DOUBLE_EQ(got->importance, 0.7);
  EXPECT_DOUBLE_EQ(got->last_reinforced, 5.0);
  auto labelled = (*store)->Label(*id, Mode::kStairDescension);
  ASSERT_TRUE(labelled.ok());
  EXPECT_EQ(labelled->confirmed_mode, Mode::kStairDescension);
  EXPECT_EQ(labelled->effective_mode(), Mode::kStairDescension);
  EXPECT_EQ(labelled->category, LtmCategory::kSafetyCritical);
  EXPECT_EQ((*store)->Label(*id, static_cast<Mode>(13)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ((*store)->Label("nope", Mode::kSittingDown).status().code(), StatusCode::kNotFound);
  auto stats = (*store)->Stats("n");
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ((*stats)[0].labelled, 1);
  EXPECT_EQ((*stats)[0].safety_critical, 1);
  ASSERT_TRUE((*store)->Delete(*id).ok());
  EXPECT_EQ((*store)->Delete(*id).code(), StatusCode::kNotFound);
  EXPECT_EQ((*store)->Get(*id).status().code(), StatusCode::kNotFound);
  auto hits = (*store)->Query(QueryAlong("n", 4, 0));
  ASSERT_TRUE(hits.ok());
  EXPECT_TRUE(hits->empty());
}

TEST_F(LtmStoreTest, EverythingSurvivesReopen) {
  std::string id;
  for (IndexKind kind : {IndexKind::kExact, IndexKind::kHnsw}) {
    LtmConfig cfg;
    cfg.index = kind;
    {
      auto store = Reopen(cfg);
      ASSERT_TRUE(store.ok()) << store.status().ToString();
      if (id.empty()) {
        auto r = (*store)->Add(MakeEvent("n", Axis(4, 0), Axis(4, 1), Mode::kLevelGround, 10.0));
        ASSERT_TRUE(r.ok());
        id = *r;
        ASSERT_TRUE((*store)->Label(id, Mode::kSittingDown).ok());
        LtmQuery q = QueryAlong("n", 4, 0);
        q.reinforce = true;
        ASSERT_TRUE((*store)->Query(q).ok());
      }
    }
    auto store = Reopen(cfg);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    auto e = (*store)->Get(id);
    ASSERT_TRUE(e.ok());
    EXPECT_EQ(e->access_count, 1);
    EXPECT_EQ(e->confirmed_mode, Mode::kSittingDown);
    EXPECT_EQ(e->image_embedding, Axis(4, 1));
    auto hits = (*store)->Query(QueryAlong("n", 4, 0));
    ASSERT_TRUE(hits.ok());
    ASSERT_EQ(hits->size(), 1U);
    EXPECT_EQ((*hits)[0].event.id, id);
    EXPECT_EQ((*store)->index_kind(), kind);
  }
}

}  // namespace
}  // namespace locomem::memory
