// A version-1 LTM file (no label source, no frame sets) is migrated in place
// when opened: its events survive, read as predictions without a frame set,
// and new events with frame sets can be added and retrieved beside them.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <thread>
#include <vector>

#include "locomem/frame_set.h"
#include "locomem/memory/ltm_store.h"
#include "support/sqlite_edit.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::ExecSql;
using testing::MakeEvent;
using testing::TempDir;

std::vector<float> UnitFrames(int axis) {
  std::vector<float> set(kFrameSetFrames * 4, 0.0f);
  for (int f = 0; f < kFrameSetFrames; ++f) set[static_cast<std::size_t>(f * 4 + axis)] = 1.0f;
  return set;
}

/// A file as version 1 wrote it: one event "old" (Stair Descension), no
/// label source and no frame-set columns, no models table.
void WriteVersionOneFile(const std::string& path) {
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    LtmEvent old = MakeEvent("site", Axis(8, 0), Axis(8, 1), Mode::kStairDescension, 10.0);
    old.id = "old";
    ASSERT_TRUE((*store)->Add(old).ok());
  }
  ExecSql(path,
          "ALTER TABLE events DROP COLUMN frame_set; ALTER TABLE events DROP COLUMN label_source;"
          "DROP TABLE models; DROP TABLE decision_inputs; DROP TABLE decision_feedback; "
          "DROP TABLE decision_configs; DROP TABLE decisions; UPDATE schema_version SET "
          "version = 1;");
}

TEST(LtmSchemaMigration, AVersionOneFileIsMigratedWhenOpened) {
  TempDir dir;
  const std::string path = dir.File("v1.db");
  WriteVersionOneFile(path);

  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto old = (*store)->Get("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->mode, Mode::kStairDescension);
  EXPECT_EQ(old->label_source, LabelSource::kPrediction);
  EXPECT_TRUE(old->frame_set.empty());

  LtmEvent fresh = MakeEvent("site", Axis(8, 0), Axis(8, 1), Mode::kSteppingOverBox, 11.0);
  fresh.id = "fresh";
  fresh.frame_set = UnitFrames(2);
  fresh.label_source = LabelSource::kSelfLabelled;
  ASSERT_TRUE((*store)->Add(fresh).ok());
  LtmQuery q;
  q.ns = "site";
  q.text_embedding = Axis(8, 0);
  q.image_embedding = Axis(8, 1);
  q.discrepancy = 1.0;
  q.frame_set = UnitFrames(2);
  q.reinforce = false;
  auto hits = (*store)->Query(q);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_EQ(hits->size(), 2u);
  EXPECT_EQ(hits->front().event.id, "fresh");
  EXPECT_NEAR(hits->front().image_similarity, 1.0, 0.01);
  // The old event has no frame set: no set similarity, and its pooled cosine
  // (another scale) does not count either.
  EXPECT_EQ((*hits)[1].image_similarity, 0.0);

  // Reopening a migrated file changes nothing.
  store->reset();
  auto again = LtmStore::Open(path);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  auto back = (*again)->Get("fresh");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->label_source, LabelSource::kSelfLabelled);
  EXPECT_EQ(back->frame_set, UnitFrames(2));
}

// Several openers of one version-1 file (a service and an admin command
// starting together) race to migrate it: one migrates, the others see
// the current version under the write lock instead of adding the columns again.
// One store per database file: of openers racing for an old file, those that
// get it migrate it (once), the others are refused while it is held.
TEST(LtmSchemaMigration, ConcurrentOpenersMigrateOnceOrAreRefused) {
  TempDir dir;
  const std::string path = dir.File("v1-race.db");
  WriteVersionOneFile(path);
  constexpr int kOpeners = 4;
  std::vector<Status> outcomes(kOpeners);
  std::vector<std::thread> openers;
  for (int i = 0; i < kOpeners; ++i) {
    openers.emplace_back([&, i] {
      auto store = LtmStore::Open(path);
      outcomes[static_cast<std::size_t>(i)] = store.ok() ? Status::Ok() : store.status();
    });
  }
  for (auto& t : openers) t.join();
  int opened = 0;
  for (const Status& s : outcomes) {
    if (s.ok()) {
      ++opened;
    } else {
      EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
      // "by this process" while the winner holds it; "by another store" when
      // the winner had closed again before the holder could be looked up.
      EXPECT_NE(s.message().find("' is in use by "), std::string::npos) << s.ToString();
    }
  }
  EXPECT_GE(opened, 1);
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto old = (*store)->Get("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->mode, Mode::kStairDescension);
}

TEST(LtmSchemaMigration, FrameSetsThatAreNotUnitFramesAreRefused) {
  TempDir dir;
  auto store = LtmStore::Open(dir.File("ltm.db"));
  ASSERT_TRUE(store.ok());
  LtmEvent e = MakeEvent("site", Axis(8, 0), Axis(8, 1), Mode::kLevelGround, 1.0);
  e.frame_set = UnitFrames(1);
  e.frame_set[0] = 1e30f;  // a scaled frame would outrank every honest one
  auto added = (*store)->Add(e);
  EXPECT_EQ(added.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(added.status().message().find("unit vector"), std::string::npos) << added.status().message();
  e.frame_set = UnitFrames(1);
  e.frame_set[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ((*store)->Add(e).status().code(), StatusCode::kInvalidArgument);
  e.frame_set.assign(kFrameSetFrames * (kMaxFrameDescriptor + 1), 0.0f);
  EXPECT_EQ((*store)->Add(e).status().code(), StatusCode::kInvalidArgument);
  // All-zero frames (a uniform image has no layout) are fine.
  e.frame_set.assign(kFrameSetFrames * 4, 0.0f);
  EXPECT_TRUE((*store)->Add(e).ok());
}

}  // namespace
}  // namespace locomem::memory
