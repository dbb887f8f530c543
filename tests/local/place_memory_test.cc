// The visual place memory end to end: frame-set descriptors that tell places
// apart, retrieval re-ranked by set similarity in a real SQLite-backed LTM,
// place recall on every event overruling words, and self-labelled memory
// improving a session as it goes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "fusion_models.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/pipeline.h"
#include "locomem/agent/place_descriptor.h"
#include "locomem/frame_set.h"
#include "locomem/memory/embedded_memory.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

namespace fs = std::filesystem;

/// Nine frames of walking through place `seed`, starting at (x0, y0). Grey,
/// so that none of the backend's colour cues (hazard yellow, ladder red,
/// cardboard) fires.
Frames Place(unsigned seed, int x0, int y0) {
  cv::Mat grey, scene;
  cv::cvtColor(local_test::TexturedScene(480, 480, seed), grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, scene, cv::COLOR_GRAY2BGR);
  return local_test::CropSequence(scene, x0, y0, 20, 0, 233);
}

/// Place() with a partly shaded upper field (neither open sky nor an
/// enclosure, so no ladder or low-space cue): only memory can tell what
/// happens here.
Frames NeutralPlace(unsigned seed, int x0, int y0) {
  Frames f = Place(seed, x0, y0);
  for (cv::Mat& frame : f.frames) {
    cv::Mat shade = frame(cv::Rect(0, 0, frame.cols * 35 / 100, frame.rows / 2));
    shade *= 0.2;
  }
  return f;
}

/// The same frames a little brighter and noisier (another moment, another light).
Frames Relit(const Frames& in, double gain, unsigned noise_seed) {
  Frames out;
  cv::theRNG().state = noise_seed;
  for (std::size_t i = 0; i < in.frames.size(); ++i) {
    cv::Mat f;
    in.frames[i].convertTo(f, -1, gain, 4.0);
    cv::Mat noise(f.size(), f.type());
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
    out.frames[i] = f + noise;
  }
  return out;
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("locomem-place-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::shared_ptr<memory::MemoryBackend> OpenMemory(const std::string& db) {
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = db;
  auto mem = memory::EmbeddedMemory::Open(mc);
  EXPECT_TRUE(mem.ok()) << mem.status().ToString();
  return std::shared_ptr<memory::MemoryBackend>(std::move(mem).value());
}

LtmEvent Remembered(const std::string& id, const Frames& frames, Mode mode, std::optional<Mode> confirmed,
                    double t) {
  ImageDescriptorEmbedder image;
  HashedTextEmbedder text;
  LtmEvent e;
  e.id = id;
  e.ns = "site";
  e.session_id = "calibration";
  e.text_embedding = *text.Embed("I'm " + std::string(ModeName(mode)));
  e.image_embedding = *image.Embed(frames);
  e.frame_set = DescribeFrameSet(frames);
  e.mode = mode;
  e.confirmed_mode = confirmed;
  e.scores.confidence = 1.0;
  e.command = "event at " + id;
  e.summary = "remembered";
  e.timestamp = t;
  return e;
}

TEST(PlaceDescriptor, FramesAreUnitVectorsAndTheSetIsComparedByBestMatch) {
  const Frames a = Place(11, 20, 30);
  const std::vector<float> set = DescribeFrameSet(a);
  ASSERT_EQ(set.size(), static_cast<std::size_t>(kFrameCount * kPlaceFrameLength));
  EXPECT_TRUE(ValidateFrameSet(set, "set").ok());
  for (int f = 0; f < kFrameCount; ++f) {
    double sq = 0.0;
    for (int k = 0; k < kPlaceFrameLength; ++k) {
      const float v = set[static_cast<std::size_t>(f * kPlaceFrameLength + k)];
      sq += static_cast<double>(v) * v;
    }
    EXPECT_NEAR(sq, 1.0, 1e-4) << "frame " << f;
  }
  EXPECT_NEAR(FrameSetSimilarity(set, set), 1.0, 1e-5);
  // The same frames in reverse order: a set comparison does not care, a
  // frame-by-frame (aligned) comparison would.
  Frames reversed;
  for (int i = 0; i < kFrameCount; ++i) reversed.frames[static_cast<std::size_t>(i)] = a.frames[8 - i];
  EXPECT_NEAR(FrameSetSimilarity(set, DescribeFrameSet(reversed)), 1.0, 1e-5);
  const std::vector<float> pooled = PoolFrameSet(set);
  ASSERT_EQ(pooled.size(), static_cast<std::size_t>(kPlaceFrameLength));
  EXPECT_TRUE(PoolFrameSet({}).empty());
}

TEST(PlaceDescriptor, TheSamePlaceSeenAgainScoresFarAboveOtherPlaces) {
  const std::vector<float> first = DescribeFrameSet(Place(21, 20, 30));
  const std::vector<float> again = DescribeFrameSet(Relit(Place(21, 44, 40), 1.15, 3));
  const double same = FrameSetSimilarity(first, again);
  double best_other = -1.0;
  for (unsigned seed : {22u, 23u, 24u, 25u, 26u}) {
    best_other = std::max(best_other, FrameSetSimilarity(again, DescribeFrameSet(Place(seed, 20, 30))));
  }
  EXPECT_GT(same, best_other + 0.1) << "same " << same << " other " << best_other;
}

TEST(PlaceMemory, RetrievalRanksTheSamePlaceFirstInARealStore) {
  TempDir dir;
  auto mem = OpenMemory(dir.File("ltm.db"));
  std::vector<LtmEvent> events;
  for (unsigned seed = 30; seed < 40; ++seed) {
    events.push_back(Remembered("place-" + std::to_string(seed), Place(seed, 10, 10), Mode::kLevelGround,
                                Mode::kLevelGround, static_cast<double>(seed)));
  }
  ASSERT_TRUE(mem->AddLtmEvents(events).ok());

  const Frames query_frames = Relit(Place(34, 40, 36), 0.9, 7);
  ImageDescriptorEmbedder image;
  LtmQuery q;
  q.ns = "site";
  q.text_embedding = events[0].text_embedding;
  q.image_embedding = *image.Embed(query_frames);
  q.frame_set = DescribeFrameSet(query_frames);
  q.discrepancy = 1.0;
  q.top_k = 5;
  q.reinforce = false;
  auto hits = mem->QueryLtm(q);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_FALSE(hits->empty());
  EXPECT_EQ(hits->front().event.id, "place-34");
  // The image similarity reported is the set similarity (8-bit codes in memory).
  EXPECT_NEAR(hits->front().image_similarity, FrameSetSimilarity(q.frame_set, events[4].frame_set), 0.01);
  for (std::size_t i = 1; i < hits->size(); ++i) {
    EXPECT_LT((*hits)[i].image_similarity, hits->front().image_similarity - 0.05) << (*hits)[i].event.id;
  }

  // The frame set and label source survive a restart.
  mem.reset();
  auto reopened = OpenMemory(dir.File("ltm.db"));
  auto back = reopened->GetLtmEvent("place-34");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->frame_set, events[4].frame_set);
  auto again = reopened->QueryLtm(q);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->front().event.id, "place-34");
}

TEST(PlaceMemory, AMalformedFrameSetIsRefusedAndChangesNothing) {
  TempDir dir;
  auto mem = OpenMemory(dir.File("ltm.db"));
  LtmEvent e = Remembered("bad", Place(41, 10, 10), Mode::kLevelGround, std::nullopt, 1.0);
  e.frame_set.pop_back();  // not nine frames
  auto added = mem->AddLtmEvent(e);
  EXPECT_EQ(added.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(added.status().message().find("frame_set"), std::string::npos) << added.status().message();
  EXPECT_EQ(mem->GetLtmEvent("bad").status().code(), StatusCode::kNotFound);
  LtmQuery q;
  q.ns = "site";
  q.text_embedding = e.text_embedding;
  q.image_embedding = e.image_embedding;
  q.frame_set = {1.0f, 2.0f};
  EXPECT_EQ(mem->QueryLtm(q).status().code(), StatusCode::kInvalidArgument);
}

class PlacePipeline : public ::testing::Test {
 public:
  void SetUp() override { memory_ = OpenMemory(dir_.File("ltm.db")); }

  Pipeline MakePipeline(Condition condition, local::LocalBackendConfig backend = {},
                        const std::string& ns = "site") {
    PipelineConfig pc;
    pc.condition = condition;
    pc.ns = ns;
    // The synthetic textures read as faint rungs to the frame analysis, which
    // gives every command some discrepancy; the default (0.25) would then
    // self-label nothing here.
    pc.self_label_max_discrepancy = 0.5;
    return Pipeline(pc, local::MakeLocalBackend(backend), std::make_shared<HashedTextEmbedder>(),
                    std::make_shared<ImageDescriptorEmbedder>(), memory_);
  }

  static Event At(const std::string& session, const std::string& id, double t, const std::string& command,
                  Frames frames) {
    Event e;
    e.session_id = session;
    e.event_id = id;
    e.timestamp = t;
    e.command = command;
    e.frames = std::move(frames);
    return e;
  }

  TempDir dir_;
  std::shared_ptr<memory::MemoryBackend> memory_;
};

TEST_F(PlacePipeline, ARememberedBoxContestsAWalkingCommand) {
  // Three confirmed events at this spot were box step-overs.
  std::vector<LtmEvent> labelled;
  for (int i = 0; i < 3; ++i) {
    labelled.push_back(Remembered("box-" + std::to_string(i), NeutralPlace(51, 10 + 12 * i, 12),
                                  Mode::kSteppingOverBox, Mode::kSteppingOverBox, 10.0 + i));
  }
  for (unsigned seed = 52; seed < 58; ++seed) {
    labelled.push_back(Remembered("walk-" + std::to_string(seed), NeutralPlace(seed, 10, 10),
                                  Mode::kLevelGround, Mode::kLevelGround, 20.0 + seed));
  }
  ASSERT_TRUE(memory_->AddLtmEvents(labelled).ok());

  const Frames here = Relit(NeutralPlace(51, 30, 20), 1.1, 9);
  Pipeline full = MakePipeline(Condition::kStmLtm);
  auto r = full.Predict(At("worker-1", "now", 500.0, "I'm going to walk on the ground.", here));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_FALSE(r->place_memories.empty());
  EXPECT_EQ(r->place_memories.front().event.effective_mode(), Mode::kSteppingOverBox);
  EXPECT_NE(r->final.chain_of_thought.find("Three earlier events at this spot were Stepping over Box"),
            std::string::npos)
      << r->final.chain_of_thought;
  // Words and remembered scenes disagree: a conflict, shown with both candidates.
  EXPECT_GT(r->initial.scores.discrepancy, 0.5);
  EXPECT_TRUE(r->final.needs_confirmation) << r->final.chain_of_thought;
  ASSERT_TRUE(r->final.conflict.has_value());
  EXPECT_EQ(r->final.conflict->command_mode, Mode::kLevelGround);
  EXPECT_EQ(r->final.conflict->scene_mode, Mode::kSteppingOverBox);
  EXPECT_LT(r->final.scores.confidence, 0.9);

  // Without long-term memory the same words and frames are level walking,
  // and the box has far less probability.
  Pipeline nomem = MakePipeline(Condition::kNoMem);
  auto plain = nomem.Predict(At("worker-2", "now-nomem", 500.0, "I'm going to walk on the ground.", here));
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->final.mode, Mode::kLevelGround);
  const auto box = static_cast<std::size_t>(ModeIndex(Mode::kSteppingOverBox));
  EXPECT_GT(r->final.mode_probabilities[box], plain->final.mode_probabilities[box] + 0.05);
  EXPECT_TRUE(plain->place_memories.empty());
}

// The opposite failure: a clear ladder command over frames that memory
// remembers, at similarity 1, as level walking (the demo's suggested request
// after its replay). Neither side may win silently: the answer asks for
// confirmation, carries both candidates and stays below p 0.9.
TEST_F(PlacePipeline, AClearLadderCommandOverRememberedLevelFramesAsksForConfirmation) {
  const Frames level = NeutralPlace(71, 10, 10);
  std::vector<LtmEvent> walked;
  for (int i = 0; i < 3; ++i) {
    LtmEvent e = Remembered("walk-" + std::to_string(i), level, Mode::kLevelGround, std::nullopt, 10.0 + i);
    e.label_source = LabelSource::kSelfLabelled;
    walked.push_back(std::move(e));
  }
  ASSERT_TRUE(memory_->AddLtmEvents(walked).ok());
  Pipeline full = MakePipeline(Condition::kStmLtm);
  auto r = full.Predict(At("me", "ladder", 500.0, "I'm climbing down the ladder", level));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->final.needs_confirmation) << r->final.chain_of_thought;
  EXPECT_LT(r->final.scores.confidence, 0.9) << r->final.chain_of_thought;
  ASSERT_TRUE(r->final.conflict.has_value()) << r->final.chain_of_thought;
  EXPECT_EQ(r->final.conflict->scene_mode, Mode::kLevelGround);
  EXPECT_TRUE(r->final.conflict->command_mode == Mode::kConstructionLadderDown ||
              r->final.conflict->command_mode == Mode::kVerticalLadderDown)
      << ModeName(r->final.conflict->command_mode);
  EXPECT_NE(r->final.chain_of_thought.find("Needs confirmation"), std::string::npos);
}

// A namespace's fusion model stored in LTM answers its STM+LTM events (and
// only its own); the Decision line names it. A model that ignores the words
// answers from the frames' classifier.
TEST_F(PlacePipeline, TheNamespacesStoredFusionModelAnswers) {
  const Frames low = local_test::LowCeiling(233);
  local::FusionModel frames_only = local::ColdDefaultFusionModel();
  frames_only.weights.fill(0.0);
  frames_only.weight(local::FusionTerm::kFrameModel) = 5.0;
  for (int m = 0; m < kModeCount; ++m) {
    frames_only.frames.centroids[static_cast<std::size_t>(m)].assign(kPlaceFrameLength, 0.0F);
    frames_only.frames.centroids[static_cast<std::size_t>(m)][static_cast<std::size_t>(m)] = 1.0F;
  }
  frames_only.frames.centroids[ModeIndex(Mode::kLowSpace)] = PoolFrameSet(DescribeFrameSet(low));
  StoredModel record;
  record.ns = "site";
  record.kind = ModelKind::kFusion;
  record.body = frames_only.ToJson();
  auto stored = memory_->PutModel(record);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();

  Pipeline site = MakePipeline(Condition::kStmLtm);
  auto r = site.Predict(At("w", "e1", 100.0, "I'm walking forward", low));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->initial.mode, Mode::kLowSpace) << r->initial.chain_of_thought;
  EXPECT_NE(r->initial.chain_of_thought.find("fusion model " + stored->id), std::string::npos)
      << r->initial.chain_of_thought;
  // Another namespace, and NoMem, keep the cold default.
  Pipeline other = MakePipeline(Condition::kStmLtm, {}, "elsewhere");
  auto o = other.Predict(At("w2", "e2", 100.0, "I'm walking forward", low));
  ASSERT_TRUE(o.ok());
  EXPECT_NE(o->initial.chain_of_thought.find("fusion model cold-default"), std::string::npos)
      << o->initial.chain_of_thought;
  Pipeline nomem = MakePipeline(Condition::kNoMem);
  auto n = nomem.Predict(At("w3", "e3", 100.0, "I'm walking forward", low));
  ASSERT_TRUE(n.ok());
  EXPECT_NE(n->initial.chain_of_thought.find("fusion model cold-default"), std::string::npos);
}

// A stored model the pipeline cannot read (stored by hand, not by a fit) is
// ignored with a warning: the cold default answers and nothing fails.
TEST_F(PlacePipeline, AnUnreadableStoredModelLeavesTheColdDefault) {
  StoredModel record;
  record.ns = "site";
  record.kind = ModelKind::kFusion;
  record.body = "{\"format\": \"locomem.fusion.v1\", \"weights\": 3}";
  ASSERT_TRUE(memory_->PutModel(record).ok());
  Pipeline site = MakePipeline(Condition::kStmLtm);
  auto r = site.Predict(At("w", "e1", 100.0, "I'm walking forward", NeutralPlace(81, 10, 10)));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NE(r->final.chain_of_thought.find("fusion model cold-default"), std::string::npos)
      << r->final.chain_of_thought;
}

TEST_F(PlacePipeline, ClearAnswersAreSelfLabelledAndGuardOverridesAreNot) {
  local::LocalBackendConfig follow_the_words;
  follow_the_words.fusion_model = local::ColdModelWithout(
      {local::FusionTerm::kStmPrior});  // so that the guard, not the STM prior, meets the forbidden mode
  Pipeline p = MakePipeline(Condition::kStmLtm, follow_the_words);
  auto clear = p.Predict(At("w", "e1", 100.0, "I'm sitting down on this bench.", NeutralPlace(61, 10, 10)));
  ASSERT_TRUE(clear.ok()) << clear.status().ToString();
  ASSERT_EQ(clear->final.mode, Mode::kSittingDown);
  EXPECT_EQ(clear->label_source, LabelSource::kSelfLabelled)
      << "v=" << clear->initial.scores.vagueness << " d=" << clear->initial.scores.discrepancy
      << " c=" << clear->final.scores.confidence << " refined=" << clear->refined;
  auto stored = memory_->GetLtmEvent("e1");
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->label_source, LabelSource::kSelfLabelled);
  EXPECT_FALSE(stored->frame_set.empty());

  // Seated: a ladder climb is forbidden next, so the guard replaces it; the
  // stored event says so and never counts as what the worker did.
  auto vetoed =
      p.Predict(At("w", "e2", 104.0, "I'm climbing up the vertical ladder.", NeutralPlace(62, 10, 10)));
  ASSERT_TRUE(vetoed.ok());
  ASSERT_TRUE(vetoed->guard.overridden) << vetoed->final.chain_of_thought;
  EXPECT_EQ(vetoed->label_source, LabelSource::kGuardOverride);
  auto stored2 = memory_->GetLtmEvent("e2");
  ASSERT_TRUE(stored2.ok());
  EXPECT_EQ(stored2->label_source, LabelSource::kGuardOverride);
}

/// Accuracy on the second half of a synthetic session: clear commands at six
/// places first, then vague commands back at the same places.
double SecondHalfAccuracy(PlacePipeline& fixture, const local::LocalBackendConfig& backend,
                          const std::string& session) {
  struct Spot {
    unsigned seed;
    Mode mode;
    const char* clear;
  };
  const Spot spots[] = {
      {71, Mode::kSittingDown, "I'm sitting down on the bench."},
      {72, Mode::kSteppingOverPipe, "I'm stepping over these pipes."},
      {73, Mode::kLowSpace, "I'm crouching under the low beam."},
      {74, Mode::kSteppingOverBox, "I'm stepping over the box."},
      {75, Mode::kStairAscension, "I'm walking up the stairs."},
      {76, Mode::kVerticalLadderUp, "I'm climbing up the vertical ladder."},
  };
  Pipeline p = fixture.MakePipeline(Condition::kStmLtm, backend, session);  // a namespace of its own
  double t = 0.0;
  int id = 0;
  for (const Spot& s : spots) {
    auto r = p.Predict(PlacePipeline::At(session, session + "-" + std::to_string(id++), t += 60.0, s.clear,
                                         NeutralPlace(s.seed, 10, 10)));
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (r.ok()) {
      EXPECT_EQ(r->final.mode, s.mode) << s.clear << "\n" << r->final.chain_of_thought;
    }
  }
  int right = 0;
  for (const Spot& s : spots) {
    auto r = p.Predict(PlacePipeline::At(session, session + "-" + std::to_string(id++), t += 60.0,
                                         "Okay, doing this one.",
                                         Relit(NeutralPlace(s.seed, 16, 12), 1.1, s.seed)));
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (r.ok() && r->final.mode == s.mode) ++right;
  }
  return static_cast<double>(right) / std::size(spots);
}

TEST_F(PlacePipeline, SelfLabelledMemoryImprovesTheSecondHalfOfAColdSession) {
  local::LocalBackendConfig no_self_labels;
  no_self_labels.ltm_self_labelled_vote = 0.0;
  no_self_labels.ltm_unlabelled_vote = 0.0;
  const double without = SecondHalfAccuracy(*this, no_self_labels, "ablation");
  const double with = SecondHalfAccuracy(*this, local::LocalBackendConfig{}, "learning");
  EXPECT_GE(with, 5.0 / 6.0) << "with self-labels " << with << ", without " << without;
  EXPECT_GT(with, without + 0.3) << "with self-labels " << with << ", without " << without;
}

}  // namespace
}  // namespace locomem::agent
