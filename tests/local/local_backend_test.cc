// The local backend end to end: a validated record, determinism, the
// explanation naming the deciding evidence, STM and LTM fusion.
#include "locomem/agent/local/local_backend.h"

#include <gtest/gtest.h>

#include <set>

#include "fusion_models.h"
#include "synthetic_frames.h"

namespace locomem::agent::local {
namespace {

Event MakeEvent(const std::string& command, Frames frames) {
  Event e;
  e.session_id = "s1";
  e.event_id = "e1";
  e.timestamp = 100.0;
  e.command = command;
  e.frames = std::move(frames);
  return e;
}

Frames LevelFrames() {
  return local_test::CropSequence(local_test::TexturedScene(320, 320, 5), 40, 40, 4, 0, 233);
}

StmContext StmWith(Mode m, double t) {
  StmContext c;
  StmEntry e;
  e.event_id = "prev";
  e.timestamp = t;
  e.mode = m;
  e.environment = "construction";
  e.primary_object = "ladder";
  c.entries.push_back(e);
  c.lines.push_back("At " + std::to_string(t) + ": " + std::string(ModeName(m)));
  return c;
}

double P(const Perception& p, Mode m) {
  return p.mode_probabilities[static_cast<std::size_t>(ModeIndex(m))];
}

TEST(LocalBackend, ProducesAValidFullRecord) {
  auto backend = MakeLocalBackend();
  EXPECT_EQ(backend->name(), "local");
  auto out = backend->Perceive(MakeEvent("I'm climbing this vertical ladder", LevelFrames()), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  const Perception& p = out->perception;
  EXPECT_TRUE(ValidatePerception(p).ok());
  EXPECT_EQ(p.mode, Mode::kVerticalLadderUp);
  ASSERT_EQ(p.mode_probabilities.size(), static_cast<std::size_t>(kModeCount));
  EXPECT_DOUBLE_EQ(p.scores.confidence, P(p, p.mode));
  EXPECT_FALSE(p.environment.empty());
  EXPECT_EQ(p.primary_object, "vertical ladder");
  EXPECT_FALSE(p.spatial_relationship.empty());
  EXPECT_NE(p.short_summary.find("I'm climbing this vertical ladder"), std::string::npos);
  for (const char* section :
       {"Frame analysis:", "Command interpretation:", "Discrepancy:", "Transition safety:"}) {
    EXPECT_NE(p.chain_of_thought.find(section), std::string::npos) << section;
  }
  EXPECT_EQ(out->usage.total(), 0);
}

TEST(LocalBackend, SameInputSameOutput) {
  auto a = MakeLocalBackend();
  auto b = MakeLocalBackend();
  const Event e = MakeEvent("I'm heading up", local_test::LowCeiling(233));
  PerceptionContext ctx;
  ctx.stm = StmWith(Mode::kLevelGround, 90.0);
  auto r1 = a->Perceive(e, ctx);
  auto r2 = a->Perceive(e, ctx);
  auto r3 = b->Perceive(e, ctx);
  ASSERT_TRUE(r1.ok() && r2.ok() && r3.ok());
  EXPECT_EQ(r1->perception.mode_probabilities, r2->perception.mode_probabilities);
  EXPECT_EQ(r1->perception.chain_of_thought, r2->perception.chain_of_thought);
  EXPECT_EQ(r1->perception.mode_probabilities, r3->perception.mode_probabilities);
  EXPECT_EQ(r1->perception.chain_of_thought, r3->perception.chain_of_thought);
}

TEST(LocalBackend, ExplanationNamesTheDecidingEvidence) {
  auto backend = MakeLocalBackend();
  // Vague command, low ceiling with hazard marking: the frames decide.
  auto out = backend->Perceive(MakeEvent("I'll get down", local_test::LowCeiling(233)), {});
  ASSERT_TRUE(out.ok());
  const Perception& p = out->perception;
  EXPECT_EQ(p.mode, Mode::kLowSpace);
  EXPECT_NE(p.chain_of_thought.find("hazard marking"), std::string::npos) << p.chain_of_thought;
  EXPECT_NE(p.chain_of_thought.find("'get down'"), std::string::npos) << p.chain_of_thought;
  EXPECT_GT(p.scores.vagueness, 0.5);
}

TEST(LocalBackend, WalkCommandWithABoxInThePathErrsOnTheSafeSide) {
  // "Walk on the ground" said in front of a box: the frames contradict the
  // command, and the safe reading is stepping over it.
  auto backend = MakeLocalBackend();
  auto out = backend->Perceive(MakeEvent("I'm going to walk on the ground.", local_test::BoxAhead(233)), {});
  ASSERT_TRUE(out.ok());
  const Perception& p = out->perception;
  EXPECT_EQ(p.mode, Mode::kSteppingOverBox);
  EXPECT_GT(p.scores.discrepancy, 0.5);
  EXPECT_NE(p.chain_of_thought.find("box-like object in the path"), std::string::npos) << p.chain_of_thought;
  EXPECT_EQ(p.primary_object, "box on the floor");

  // The same command on a clear grating is plain walking. (The same event id
  // with other frames: the backend must analyse the new frames, not reuse
  // its cached analysis of the box.)
  auto clear = backend->Perceive(
      MakeEvent("I'm going to walk on the ground.", local_test::BoxAhead(233, {.frames_with_box = 0})), {});
  ASSERT_TRUE(clear.ok());
  EXPECT_EQ(clear->perception.mode, Mode::kLevelGround);
}

TEST(LocalBackend, AfterClimbingUpAConstructionLadderTheWayIsDown) {
  auto backend = MakeLocalBackend();
  PerceptionContext ctx;
  ctx.stm = StmWith(Mode::kConstructionLadderUp, 90.0);
  auto out = backend->Perceive(MakeEvent("I'm climbing down", LevelFrames()), ctx);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->perception.mode, Mode::kConstructionLadderDown);
  EXPECT_NE(out->perception.chain_of_thought.find("construction ladder"), std::string::npos);
  // Without STM the ladder type is open.
  auto cold = backend->Perceive(MakeEvent("I'm climbing down", LevelFrames()), {});
  ASSERT_TRUE(cold.ok());
  EXPECT_LT(P(cold->perception, Mode::kConstructionLadderDown),
            P(out->perception, Mode::kConstructionLadderDown));
  EXPECT_GT(out->perception.scores.importance, 0.6);  // safety-critical descent
}

// The ablation switches (LocalRules) take a rule out and nothing else.
TEST(LocalBackend, ASwitchedOffRuleIsNotApplied) {
  LocalBackendConfig off;
  off.rules.after_ladder_up = false;
  PerceptionContext ctx;
  ctx.stm = StmWith(Mode::kConstructionLadderUp, 90.0);
  const Event e = MakeEvent("I'm climbing down", LevelFrames());
  auto with_rule = MakeLocalBackend()->Perceive(e, ctx);
  auto without = MakeLocalBackend(off)->Perceive(e, ctx);
  ASSERT_TRUE(with_rule.ok() && without.ok());
  EXPECT_GT(P(with_rule->perception, Mode::kConstructionLadderDown),
            P(without->perception, Mode::kConstructionLadderDown));
  EXPECT_NE(with_rule->perception.chain_of_thought.find("ladder just climbed"), std::string::npos);
  EXPECT_EQ(without->perception.chain_of_thought.find("ladder just climbed"), std::string::npos);
}

TEST(LocalBackend, EachRuleSwitchNamesItsOwnField) {
  std::set<std::string_view> names;
  for (const LocalRuleSwitch& sw : LocalRuleSwitches()) {
    EXPECT_TRUE(names.insert(sw.name).second) << sw.name;
    LocalRules r;
    r.*sw.field = false;
    int off = 0;
    for (const LocalRuleSwitch& other : LocalRuleSwitches()) off += (r.*other.field) ? 0 : 1;
    EXPECT_EQ(off, 1) << sw.name;
  }
  EXPECT_FALSE(names.empty());
}

TEST(LocalBackend, RefineUsesLabelledMemory) {
  auto backend = MakeLocalBackend();
  const Event e = MakeEvent("I'm lowering down", LevelFrames());
  auto initial = backend->Perceive(e, {});
  ASSERT_TRUE(initial.ok());
  std::vector<LtmHit> hits;
  for (int i = 0; i < 3; ++i) {
    LtmHit h;
    h.event.id = "l" + std::to_string(i);
    h.event.command = "I'm lowering down";
    h.event.mode = Mode::kLowSpace;
    h.event.confirmed_mode = Mode::kSittingDown;  // the label wins over the stored mode
    h.text_similarity = 0.98;
    h.image_similarity = 0.85;
    h.similarity = 0.97;
    h.composite = 0.8;
    hits.push_back(h);
  }
  auto refined = backend->Refine(e, {}, hits, initial->perception);
  ASSERT_TRUE(refined.ok());
  // How far the labels move the answer is the fitted model's business; that
  // they move it towards the label is the backend's.
  EXPECT_GT(P(refined->perception, Mode::kSittingDown), P(initial->perception, Mode::kSittingDown) + 0.05);
  EXPECT_NE(refined->perception.chain_of_thought.find("Memory: 3 similar past events (3 labelled)"),
            std::string::npos)
      << refined->perception.chain_of_thought;
  // Unconfirmed memories count less than labelled ones.
  for (auto& h : hits) h.event.confirmed_mode.reset(), h.event.mode = Mode::kSittingDown;
  auto weak = backend->Refine(e, {}, hits, initial->perception);
  ASSERT_TRUE(weak.ok());
  // (Both may reach the conflict cap on the answer: compare what is left for
  // the initial reading.)
  EXPECT_GT(P(weak->perception, initial->perception.mode), P(refined->perception, initial->perception.mode));
}

TEST(LocalBackend, RefineWithUnrelatedMemoryChangesLittle) {
  auto backend = MakeLocalBackend();
  const Event e = MakeEvent("I'm stepping over these pipes", LevelFrames());
  auto initial = backend->Perceive(e, {});
  ASSERT_TRUE(initial.ok());
  LtmHit h;
  h.event.command = "I'm walking";
  h.event.mode = Mode::kLevelGround;
  h.text_similarity = 0.4;   // below the text information floor (0.55)
  h.image_similarity = 0.4;  // below the image information floor (0.45)
  h.similarity = 0.4;
  h.composite = 0.5;
  auto refined = backend->Refine(e, {}, {h}, initial->perception);
  ASSERT_TRUE(refined.ok());
  EXPECT_EQ(refined->perception.mode, Mode::kSteppingOverPipe);
  EXPECT_NEAR(P(refined->perception, Mode::kSteppingOverPipe),
              P(initial->perception, Mode::kSteppingOverPipe), 1e-6);
}

std::vector<LtmHit> SamePlaceOtherWords() {
  std::vector<LtmHit> hits;
  for (int i = 0; i < 3; ++i) {
    LtmHit h;
    h.event.id = "p" + std::to_string(i);
    h.event.command = "I'm stepping over these pipes";
    h.event.mode = Mode::kSteppingOverPipe;
    h.event.confirmed_mode = Mode::kSteppingOverPipe;
    h.text_similarity = 0.3;    // unrelated words
    h.image_similarity = 0.95;  // the same place
    h.similarity = 0.9;
    h.composite = 0.7;
    hits.push_back(h);
  }
  return hits;
}

// When the command disagrees with the frames (high discrepancy), what similar
// places were decides: the memory vote blends text and image similarity by
// the event's discrepancy, like retrieval. With no discrepancy the same hits,
// similar only in image, do not vote (place memory switched off here; it is
// tested below).
TEST(LocalBackend, RefineWeighsImageSimilarityByDiscrepancy) {
  LocalBackendConfig cfg;
  cfg.fusion_model = ColdModelWithout({FusionTerm::kWeakPlace, FusionTerm::kStrongPlace});
  auto backend = MakeLocalBackend(cfg);
  const Event e = MakeEvent("I'm moving", LevelFrames());
  auto initial = backend->Perceive(e, {});
  ASSERT_TRUE(initial.ok());
  const std::vector<LtmHit> hits = SamePlaceOtherWords();
  Perception conflicted = initial->perception;
  conflicted.scores.discrepancy = 0.9;
  auto by_image = backend->Refine(e, {}, hits, conflicted);
  ASSERT_TRUE(by_image.ok());
  Perception agreeing = initial->perception;
  agreeing.scores.discrepancy = 0.0;
  auto by_text = backend->Refine(e, {}, hits, agreeing);
  ASSERT_TRUE(by_text.ok());
  // (A conflict caps the answer at 0.85, so the rest shares 0.15: compare ratios.)
  EXPECT_GT(P(by_image->perception, Mode::kSteppingOverPipe),
            3.0 * P(by_text->perception, Mode::kSteppingOverPipe));
  EXPECT_NEAR(P(by_text->perception, Mode::kSteppingOverPipe),
              P(initial->perception, Mode::kSteppingOverPipe), 1e-6);
}

// Place memory: recalled events whose frames look like these are visual
// evidence learned from the site, whatever the command said; they join the
// frames' side of the fusion (in Perceive as in Refine) and the explanation
// names them.
TEST(LocalBackend, PlaceMemoryCountsAsVisualEvidenceWhateverWasSaid) {
  const Event e = MakeEvent("I'm moving", LevelFrames());
  LocalBackendConfig off;
  off.fusion_model = ColdModelWithout({FusionTerm::kWeakPlace, FusionTerm::kStrongPlace});
  auto with_place = MakeLocalBackend();
  auto without = MakeLocalBackend(off);
  PerceptionContext recalled;
  recalled.place_memories = SamePlaceOtherWords();
  auto placed = with_place->Perceive(e, recalled);
  auto plain = without->Perceive(e, recalled);
  auto nothing = with_place->Perceive(e, {});
  ASSERT_TRUE(placed.ok() && plain.ok() && nothing.ok());
  EXPECT_GT(P(placed->perception, Mode::kSteppingOverPipe),
            P(plain->perception, Mode::kSteppingOverPipe) + 0.05);
  EXPECT_NE(
      placed->perception.chain_of_thought.find(
          "Place memory: Three earlier events at this spot were Stepping over Pipe (labelled 'I'm stepping "
          "over these pipes' (SoP, frames 0.95)"),
      std::string::npos)
      << placed->perception.chain_of_thought;
  EXPECT_EQ(plain->perception.chain_of_thought.find("Place memory"), std::string::npos);
  EXPECT_NEAR(P(plain->perception, Mode::kSteppingOverPipe), P(nothing->perception, Mode::kSteppingOverPipe),
              1e-9);
  // Frames that only resemble a past place loosely (below the place floor) teach nothing.
  PerceptionContext loose;
  loose.place_memories = SamePlaceOtherWords();
  for (auto& h : loose.place_memories) h.image_similarity = 0.5;
  auto unmoved = with_place->Perceive(e, loose);
  ASSERT_TRUE(unmoved.ok());
  EXPECT_NEAR(P(unmoved->perception, Mode::kSteppingOverPipe),
              P(nothing->perception, Mode::kSteppingOverPipe), 1e-9);
  // A guard override is never trusted as what happened there.
  PerceptionContext overridden;
  overridden.place_memories = SamePlaceOtherWords();
  for (auto& h : overridden.place_memories) {
    h.event.confirmed_mode.reset();
    h.event.label_source = LabelSource::kGuardOverride;
  }
  auto ignored = with_place->Perceive(e, overridden);
  ASSERT_TRUE(ignored.ok());
  EXPECT_NEAR(P(ignored->perception, Mode::kSteppingOverPipe),
              P(nothing->perception, Mode::kSteppingOverPipe), 1e-9);
  // Self-labelled memories count, less than confirmed ones.
  PerceptionContext self;
  self.place_memories = SamePlaceOtherWords();
  for (auto& h : self.place_memories) {
    h.event.confirmed_mode.reset();
    h.event.label_source = LabelSource::kSelfLabelled;
  }
  auto learned = with_place->Perceive(e, self);
  ASSERT_TRUE(learned.ok());
  EXPECT_GT(P(learned->perception, Mode::kSteppingOverPipe), P(nothing->perception, Mode::kSteppingOverPipe));
  // (Both may reach the conflict cap on the pipe: compare what is left for the words' reading.)
  EXPECT_GT(P(learned->perception, Mode::kLevelGround), P(placed->perception, Mode::kLevelGround));
}

// Refine reuses Perceive's frame analysis of the same event; the answer must
// be exactly what a fresh backend computes, and other frames under the same
// event id must never get the cached analysis.
TEST(LocalBackend, ReusedAnalysisNeverChangesTheAnswer) {
  auto warm = MakeLocalBackend();
  const Event e = MakeEvent("I'm going up", LevelFrames());
  auto initial = warm->Perceive(e, {});
  ASSERT_TRUE(initial.ok());
  auto reused = warm->Refine(e, {}, {}, initial->perception);
  auto fresh = MakeLocalBackend()->Refine(e, {}, {}, initial->perception);
  ASSERT_TRUE(reused.ok());
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ(reused->perception.mode_probabilities, fresh->perception.mode_probabilities);
  EXPECT_EQ(reused->perception.chain_of_thought, fresh->perception.chain_of_thought);

  const Event other = MakeEvent("I'm going up", local_test::HorizontalRungs(233, 20));  // same id "e1"
  auto other_warm = warm->Refine(other, {}, {}, initial->perception);
  auto other_fresh = MakeLocalBackend()->Refine(other, {}, {}, initial->perception);
  ASSERT_TRUE(other_warm.ok());
  ASSERT_TRUE(other_fresh.ok());
  EXPECT_EQ(other_warm->perception.mode_probabilities, other_fresh->perception.mode_probabilities);
  EXPECT_NE(other_warm->perception.mode_probabilities, reused->perception.mode_probabilities);
}

TEST(LocalBackend, ExpiredDeadlineIsReported) {
  auto backend = MakeLocalBackend();
  PerceptionContext ctx;
  ctx.deadline = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  auto out = backend->Perceive(MakeEvent("I'm walking", LevelFrames()), ctx);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kDeadlineExceeded);
}

TEST(LocalBackend, InvalidConfigIsClampedNotFatal) {
  LocalBackendConfig cfg;
  cfg.ltm_labelled_vote = -3.0;
  cfg.place_kernel = -1.0;
  cfg.analysis_side = 100000;
  auto backend = MakeLocalBackend(cfg);
  auto out = backend->Perceive(MakeEvent("I'm walking", LevelFrames()), {});
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->perception.mode, Mode::kLevelGround);
}

TEST(LocalBackend, EmptyFramesStillAnswerFromTheCommand) {
  auto backend = MakeLocalBackend();
  auto out = backend->Perceive(MakeEvent("I'm sitting down", Frames{}), {});
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->perception.mode, Mode::kSittingDown);
  EXPECT_NE(out->perception.chain_of_thought.find("vision not used"), std::string::npos);
}

}  // namespace
}  // namespace locomem::agent::local
