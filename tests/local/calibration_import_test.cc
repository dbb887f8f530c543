// Site calibration: a tiny labelled walk written to a temp dir is imported
// into a real SQLite LTM (EmbeddedMemory) as confirmed events.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "locomem/agent/embedders.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/memory/embedded_memory.h"
#include "synthetic_frames.h"

namespace locomem::agent::local {
namespace {

namespace fs = std::filesystem;

class CalibrationImport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("locomem_local_calib_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "images");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void WriteImage(const std::string& id, const Frames& f) {
    std::ofstream(dir_ / "images" / (id + ".jpg"), std::ios::binary) << local_test::EncodeGridJpeg(f);
  }
  void WriteJson(const std::string& text) { std::ofstream(dir_ / "data.json") << text; }
  void WriteWalk() {
    WriteImage("a1", local_test::HorizontalRungs(233, 24));
    WriteImage("b2", local_test::LowCeiling(233));
    WriteImage("c3", local_test::CropSequence(local_test::TexturedScene(320, 320, 3), 20, 20, 3, 0, 233));
    WriteJson(R"([
      {"id":"a1","timestamp_start":"00:00:05.250","timestamp_end":"00:00:06.000","command":"Up the fixed ladder",
       "command_type":"Clear","locomotion_mode":"Vertical Ladder Up Climbing"},
      {"id":"b2","timestamp_start":"00:00:20.000","timestamp_end":"00:00:21.000","command":"Get down",
       "command_type":"Vague","locomotion_mode":"Low Space Navigation"},
      {"id":"c3","timestamp_start":"00:01:02.500","timestamp_end":"00:01:03.000","command":"Walking on",
       "command_type":"Clear","locomotion_mode":"Level-Ground Navigation"}])");
  }

  fs::path dir_;
};

TEST_F(CalibrationImport, ImportsConfirmedEventsIntoSqlite) {
  WriteWalk();
  const std::string db = (dir_ / "ltm.sqlite").string();
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = db;
  auto mem = memory::EmbeddedMemory::Open(mc);
  ASSERT_TRUE(mem.ok()) << mem.status().ToString();
  const EmbedderConfig ec;
  auto te = MakeTextEmbedder(ec);
  auto ie = MakeImageEmbedder(ec);
  ASSERT_TRUE(te.ok() && ie.ok());
  auto backend = MakeLocalBackend();
  ImportOptions io;
  io.ns = "site-a";
  auto rep = ImportLabelledWalk(dir_.string(), **mem, **te, **ie, *backend, io);
  ASSERT_TRUE(rep.ok()) << rep.status().ToString();
  EXPECT_EQ(rep->imported, 3u);
  EXPECT_EQ(rep->safety_critical, 1u);  // Low Space Navigation

  auto stats = (*mem)->GetLtmStats("site-a");
  ASSERT_TRUE(stats.ok());
  ASSERT_EQ(stats->size(), 1u);
  EXPECT_EQ((*stats)[0].events, 3);
  EXPECT_EQ((*stats)[0].labelled, 3);

  auto first = (*mem)->GetLtmEvent(rep->ids[0]);
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(first->confirmed_mode.has_value());
  EXPECT_EQ(*first->confirmed_mode, Mode::kVerticalLadderUp);
  EXPECT_DOUBLE_EQ(first->timestamp, 5.25);
  EXPECT_EQ(first->command, "Up the fixed ladder");
  EXPECT_EQ(static_cast<int>(first->text_embedding.size()), (*te)->dimension());
  EXPECT_EQ(static_cast<int>(first->image_embedding.size()), (*ie)->dimension());

  // Retrieval with the same command finds the labelled event first.
  LtmQuery q;
  q.ns = "site-a";
  q.text_embedding = *(*te)->Embed("Get down");
  auto ev = LoadEvent(LoadLabelledWalk(dir_.string())->at(1), "s");
  ASSERT_TRUE(ev.ok());
  q.image_embedding = *(*ie)->Embed(ev->frames);
  q.top_k = 3;
  auto hits = (*mem)->QueryLtm(q);
  ASSERT_TRUE(hits.ok());
  ASSERT_FALSE(hits->empty());
  EXPECT_EQ(hits->front().event.effective_mode(), Mode::kLowSpace);

  // Durable: a reopened store still has the events.
  mem->reset();
  auto reopened = memory::EmbeddedMemory::Open(mc);
  ASSERT_TRUE(reopened.ok());
  auto again = (*reopened)->GetLtmStats("site-a");
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->size(), 1u);
  EXPECT_EQ((*again)[0].events, 3);
}

TEST_F(CalibrationImport, LimitImportsOnlyTheFirstEvents) {
  WriteWalk();
  auto mem = memory::EmbeddedMemory::Open({});
  ASSERT_TRUE(mem.ok());
  auto te = MakeTextEmbedder({});
  auto ie = MakeImageEmbedder({});
  auto backend = MakeLocalBackend();
  ImportOptions io;
  io.limit = 2;
  auto rep = ImportLabelledWalk(dir_.string(), **mem, **te, **ie, *backend, io);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(rep->imported, 2u);
}

TEST_F(CalibrationImport, ErrorsNameTheProblem) {
  auto mem = memory::EmbeddedMemory::Open({});
  auto te = MakeTextEmbedder({});
  auto ie = MakeImageEmbedder({});
  auto backend = MakeLocalBackend();
  auto missing = ImportLabelledWalk(dir_.string(), **mem, **te, **ie, *backend);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  WriteJson(R"([{"id":"x","timestamp_start":"00:00:01.000","command":"hi","locomotion_mode":"Flying"}])");
  auto bad_mode = LoadLabelledWalk(dir_.string());
  ASSERT_FALSE(bad_mode.ok());
  EXPECT_EQ(bad_mode.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_mode.status().message().find("'Flying'"), std::string::npos);

  WriteJson(R"([{"id":"x","timestamp_start":"soon","command":"hi","locomotion_mode":"Sitting Down"}])");
  EXPECT_EQ(LoadLabelledWalk(dir_.string()).status().code(), StatusCode::kInvalidArgument);

  WriteJson(
      R"([{"id":"../etc","timestamp_start":"00:00:01","command":"hi","locomotion_mode":"Sitting Down"}])");
  EXPECT_EQ(LoadLabelledWalk(dir_.string()).status().code(), StatusCode::kInvalidArgument);

  // A referenced image that does not exist fails the import and names the event.
  WriteJson(
      R"([{"id":"nope","timestamp_start":"00:00:01","command":"hi","locomotion_mode":"Sitting Down"}])");
  auto no_image = ImportLabelledWalk(dir_.string(), **mem, **te, **ie, *backend);
  ASSERT_FALSE(no_image.ok());
  EXPECT_NE(no_image.status().message().find("nope"), std::string::npos);
  // Nothing was stored (an empty namespace may also be reported as absent).
  auto stats = (*mem)->GetLtmStats("default");
  if (stats.ok()) {
    for (const auto& s : *stats) EXPECT_EQ(s.events, 0);
  }
}

TEST(ClockTime, ParsesDatasetTimestamps) {
  EXPECT_DOUBLE_EQ(*ParseClockTime("00:01:20.500"), 80.5);
  EXPECT_DOUBLE_EQ(*ParseClockTime("01:00:00.000"), 3600.0);
  EXPECT_DOUBLE_EQ(*ParseClockTime("02:03.5"), 123.5);
  EXPECT_DOUBLE_EQ(*ParseClockTime("42"), 42.0);
  EXPECT_FALSE(ParseClockTime("").ok());
  EXPECT_FALSE(ParseClockTime("1:2:3:4").ok());
  EXPECT_FALSE(ParseClockTime("aa:bb").ok());
  EXPECT_FALSE(ParseClockTime("-1").ok());
}

}  // namespace
}  // namespace locomem::agent::local
