// The per-event pipeline with a scripted backend and the real EmbeddedMemory
// on a temp SQLite file: the three ablation paths, refinement from LTM, the
// guard, degradation and bad input (the clarity formula: clarity_test.cc).
#include "locomem/agent/pipeline.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

#include "locomem/agent/embedders.h"
#include "pipeline_support.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using testing::P;
using testing::ScriptedBackend;

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    memory_ = testing::OpenMemory(dir_.file("ltm.db"));
    ASSERT_NE(memory_, nullptr);
    switchable_ = std::make_shared<testing::SwitchableMemory>(memory_);
  }
  std::unique_ptr<Pipeline> Make(Condition c, bool guard = true) {
    PipelineConfig cfg;
    cfg.condition = c;
    cfg.guard_enabled = guard;
    cfg.ns = "site-a";
    return std::make_unique<Pipeline>(cfg, backend_, std::make_shared<HashedTextEmbedder>(),
                                      std::make_shared<ImageDescriptorEmbedder>(), switchable_);
  }
  static Event Ev(const std::string& session, double ts, const std::string& command, int seed = 0) {
    Event e;
    e.session_id = session;
    e.timestamp = ts;
    e.command = command;
    e.frames = frames_[static_cast<std::size_t>(seed % 3)];
    return e;
  }
  std::int64_t LtmEvents() {
    auto stats = memory_->GetLtmStats("site-a");
    if (!stats.ok() || stats->empty()) return 0;
    return (*stats)[0].events;
  }
  std::vector<StmEntry> Stm(const std::string& session) {
    auto c = memory_->GetStmContext(session, std::nullopt);
    return c.ok() ? c->entries : std::vector<StmEntry>{};
  }
  static std::vector<std::string> Stages(const PredictionResult& r) {
    std::vector<std::string> s;
    for (const auto& t : r.timings) s.push_back(t.stage);
    return s;
  }

  static inline const std::array<Frames, 3> frames_ = {
      testing::SyntheticFrames(0), testing::SyntheticFrames(1), testing::SyntheticFrames(2)};
  testing::TempDir dir_;
  std::shared_ptr<memory::EmbeddedMemory> memory_;
  std::shared_ptr<testing::SwitchableMemory> switchable_;
  std::shared_ptr<ScriptedBackend> backend_ = std::make_shared<ScriptedBackend>();
};

TEST_F(PipelineTest, NoMemUsesNoContextNeverRefinesAndStoresNothing) {
  auto p = Make(Condition::kNoMem);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLowSpace, 0.1, 0.9, 0.9));  // clarity 0.07: would refine in STM+LTM
  auto a = p->Predict(Ev("w1", 10, "I'm walking."));
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b = p->Predict(Ev("w1", 15, "Going there."));
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_FALSE(b->refined);
  EXPECT_LE(b->clarity, b->threshold);
  EXPECT_EQ(b->final.mode, Mode::kLowSpace);
  const auto calls = backend_->calls();
  ASSERT_EQ(calls.size(), 2u);
  for (const auto& c : calls) {
    EXPECT_EQ(c.kind, "perceive");
    EXPECT_TRUE(c.stm.entries.empty());
    EXPECT_TRUE(c.stm.lines.empty());
  }
  EXPECT_TRUE(Stm("w1").empty());
  EXPECT_EQ(LtmEvents(), 0);
  EXPECT_EQ(Stages(*b), (std::vector<std::string>{"perceive", "guard", "total"}));
  EXPECT_EQ(b->condition, Condition::kNoMem);
  EXPECT_EQ(b->backend, "scripted");
  EXPECT_EQ(b->llm_tokens, 15);
}

TEST_F(PipelineTest, NoMemGuardUsesThePipelinesOwnLastMode) {
  auto p = Make(Condition::kNoMem);
  backend_->Perceives(P(Mode::kConstructionLadderUp, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  ASSERT_TRUE(p->Predict(Ev("w1", 10, "I'm climbing this construction ladder.")).ok());
  auto r = p->Predict(Ev("w1", 20, "I'm walking forward."));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->guard.overridden);
  EXPECT_EQ(r->guard.original_mode, Mode::kLevelGround);
  EXPECT_EQ(r->final.mode, Mode::kConstructionLadderDown);
  EXPECT_EQ(r->initial.mode, Mode::kLevelGround);
  EXPECT_NE(r->final.chain_of_thought.find("Safety guard:"), std::string::npos);
}

TEST_F(PipelineTest, NoMemGuardIgnoresAPreviousModeOlderThanTheStmWindow) {
  auto p = Make(Condition::kNoMem);
  // Sitting down, then walking a minute later: the worker stood up unobserved;
  // the sitting-down record is stale and must not turn the walk into a stand-up.
  backend_->Perceives(P(Mode::kSittingDown, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.7, 0.4, 0.4));
  ASSERT_TRUE(p->Predict(Ev("w1", 10, "I'm sitting down.")).ok());
  auto late = p->Predict(Ev("w1", 70, "I'm walking."));
  ASSERT_TRUE(late.ok()) << late.status().ToString();
  EXPECT_FALSE(late->guard.overridden);
  EXPECT_FALSE(late->guard.previous_mode.has_value());
  EXPECT_EQ(late->final.mode, Mode::kLevelGround);
  EXPECT_DOUBLE_EQ(late->final.scores.confidence, 0.7);

  // A ladder ascent, then "I'm standing up" 60 s later: not judged either.
  backend_->Perceives(P(Mode::kConstructionLadderUp, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kStandingUp, 0.7, 0.4, 0.4));
  ASSERT_TRUE(p->Predict(Ev("w2", 10, "I'm climbing this construction ladder.")).ok());
  auto up = p->Predict(Ev("w2", 70, "I'm standing up."));
  ASSERT_TRUE(up.ok()) << up.status().ToString();
  EXPECT_FALSE(up->guard.overridden);
  EXPECT_EQ(up->final.mode, Mode::kStandingUp);

  // Within 10 s the sitting-down record is judged against.
  backend_->Perceives(P(Mode::kSittingDown, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.7, 0.4, 0.4));
  ASSERT_TRUE(p->Predict(Ev("w3", 10, "I'm sitting down.")).ok());
  auto soon = p->Predict(Ev("w3", 19, "I'm walking."));
  ASSERT_TRUE(soon.ok()) << soon.status().ToString();
  EXPECT_TRUE(soon->guard.overridden);
  ASSERT_TRUE(soon->guard.previous_mode.has_value());
  EXPECT_EQ(*soon->guard.previous_mode, Mode::kSittingDown);
  EXPECT_EQ(soon->final.mode, Mode::kStandingUp);
}

TEST_F(PipelineTest, TheGuardWindowIsAPipelineSetting) {
  PipelineConfig cfg;
  cfg.condition = Condition::kNoMem;
  cfg.guard_window_seconds = 5;
  Pipeline p(cfg, backend_, nullptr, nullptr, nullptr);
  backend_->Perceives(P(Mode::kSittingDown, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.7, 0.4, 0.4));
  ASSERT_TRUE(p.Predict(Ev("w1", 10, "I'm sitting down.")).ok());
  auto at_edge = p.Predict(Ev("w1", 15, "I'm walking."));  // exactly 5 s: inside, as in STM
  ASSERT_TRUE(at_edge.ok());
  EXPECT_TRUE(at_edge->guard.overridden);
  backend_->Perceives(P(Mode::kSittingDown, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.7, 0.4, 0.4));
  ASSERT_TRUE(p.Predict(Ev("w2", 10, "I'm sitting down.")).ok());
  auto stale = p.Predict(Ev("w2", 15.5, "I'm walking."));
  ASSERT_TRUE(stale.ok());
  EXPECT_FALSE(stale->guard.overridden);
  EXPECT_EQ(stale->final.mode, Mode::kLevelGround);
}

TEST_F(PipelineTest, AClearConfidentCommandIsKeptAgainstAnUncertainPreviousMode) {
  for (Condition c : {Condition::kNoMem, Condition::kStmOnly}) {
    SCOPED_TRACE(std::string(ConditionName(c)));
    auto p = Make(c);
    const std::string session = "kept-" + std::string(ConditionName(c) == "nomem" ? "n" : "s");
    // An ascent the model was unsure of (0.3), then a clear, confident stand-up.
    backend_->Perceives(P(Mode::kConstructionLadderUp, 0.3, 0.5, 0.5));
    backend_->Perceives(P(Mode::kStandingUp, 0.95, 0.1, 0.1));
    ASSERT_TRUE(p->Predict(Ev(session, 10, "I'm climbing up.")).ok());
    auto r = p->Predict(Ev(session, 20, "I'm standing up."));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_FALSE(r->guard.overridden);
    EXPECT_TRUE(r->guard.kept);
    ASSERT_TRUE(r->guard.previous_mode.has_value());
    EXPECT_EQ(*r->guard.previous_mode, Mode::kConstructionLadderUp);
    EXPECT_EQ(r->final.mode, Mode::kStandingUp);
    EXPECT_DOUBLE_EQ(r->final.scores.confidence, 0.95);
    EXPECT_NE(r->final.chain_of_thought.find("Safety guard: Standing Up is not allowed after Construction "
                                             "Ladder Up Climbing"),
              std::string::npos)
        << r->final.chain_of_thought;
    EXPECT_NE(r->final.chain_of_thought.find("kept: the previous mode was uncertain"), std::string::npos);
  }
}

TEST_F(PipelineTest, AnImprobableReplacementIsTheConservativeModeAwaitingConfirmation) {
  auto p = Make(Condition::kStmOnly);
  // A confident ascent, then a stand-up whose only allowed alternative is 0.06
  // "keep climbing": the guard answers the descent (level ground is forbidden
  // on the ladder), with that mode's own probability, and asks to confirm.
  backend_->Perceives(P(Mode::kConstructionLadderUp, 0.95, 0.1, 0.1));
  Perception su = P(Mode::kStandingUp, 0.93, 0.5, 0.5);
  su.mode_probabilities.assign(12, 0.0);
  su.mode_probabilities[ModeIndex(Mode::kStandingUp)] = 0.92;
  su.mode_probabilities[ModeIndex(Mode::kConstructionLadderUp)] = 0.06;
  su.mode_probabilities[ModeIndex(Mode::kConstructionLadderDown)] = 0.02;
  backend_->Perceives(su);
  ASSERT_TRUE(p->Predict(Ev("conf", 10, "I'm climbing this construction ladder.")).ok());
  auto r = p->Predict(Ev("conf", 15, "Standing up."));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->guard.overridden);
  EXPECT_TRUE(r->guard.needs_confirmation);
  EXPECT_EQ(r->guard.original_mode, Mode::kStandingUp);
  EXPECT_EQ(r->final.mode, Mode::kConstructionLadderDown);
  EXPECT_DOUBLE_EQ(r->final.scores.confidence, 0.02);
  EXPECT_NE(r->final.chain_of_thought.find("Safety guard: "), std::string::npos);
  EXPECT_NE(r->final.chain_of_thought.find("needs confirmation"), std::string::npos)
      << r->final.chain_of_thought;
  ASSERT_FALSE(Stm("conf").empty());
  EXPECT_EQ(Stm("conf")[0].mode, Mode::kConstructionLadderDown);
  EXPECT_DOUBLE_EQ(Stm("conf")[0].scores.confidence, 0.02);

  // The answer awaiting confirmation is an uncertain previous mode: the
  // worker's clear repetition is kept instead of being judged against it.
  backend_->Perceives(P(Mode::kStandingUp, 0.95, 0.1, 0.1));
  auto again = p->Predict(Ev("conf", 18, "I'm standing up."));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_TRUE(again->guard.kept);
  EXPECT_FALSE(again->guard.overridden);
  EXPECT_EQ(again->final.mode, Mode::kStandingUp);
}

TEST_F(PipelineTest, StmOnlyPassesTheSessionsContextAndStoresOnlyStm) {
  auto p = Make(Condition::kStmOnly);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLowSpace, 0.1, 0.9, 0.9));
  ASSERT_TRUE(p->Predict(Ev("w1", 10, "I'm walking.")).ok());
  auto r = p->Predict(Ev("w1", 20, "Going under."));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->refined);
  const auto calls = backend_->calls();
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_TRUE(calls[0].stm.entries.empty());
  ASSERT_EQ(calls[1].stm.entries.size(), 1u);
  EXPECT_EQ(calls[1].stm.entries[0].mode, Mode::kLevelGround);
  ASSERT_EQ(calls[1].stm.lines.size(), 1u);
  EXPECT_NE(calls[1].stm.lines[0].find(
                "Level-Ground Navigation in a construction environment, interacting with a ladder"),
            std::string::npos)
      << calls[1].stm.lines[0];
  const auto stm = Stm("w1");
  ASSERT_EQ(stm.size(), 2u);
  EXPECT_EQ(stm[0].mode, Mode::kLowSpace);  // newest first
  EXPECT_EQ(stm[0].command, "Going under.");
  EXPECT_EQ(LtmEvents(), 0);
  EXPECT_EQ(Stages(*r), (std::vector<std::string>{"stm_read", "perceive", "guard", "store", "total"}));
}

TEST_F(PipelineTest, StmLtmStoresClearEventsWithoutRefinement) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kVerticalLadderUp, 0.9, 0.1, 0.1, 0.8, "climbing the vertical ladder"));
  auto r = p->Predict(Ev("w1", 10, "I wanna climb this vertical ladder."));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(r->clarity, r->threshold);
  EXPECT_FALSE(r->refined);
  EXPECT_TRUE(r->retrieved.empty());
  EXPECT_EQ(LtmEvents(), 1);
  auto stored = memory_->GetLtmEvent(r->event_id);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(stored->mode, Mode::kVerticalLadderUp);
  EXPECT_EQ(stored->ns, "site-a");
  EXPECT_EQ(stored->text_embedding.size(), 768u);
  EXPECT_EQ(stored->image_embedding.size(), 768u);
  EXPECT_EQ(stored->summary, "climbing the vertical ladder");
  EXPECT_EQ(stored->command, "I wanna climb this vertical ladder.");
  EXPECT_DOUBLE_EQ(stored->importance, 0.8);
  EXPECT_EQ(stored->category, LtmCategory::kRoutine);
  EXPECT_EQ(Stm("w1").size(), 1u);
  EXPECT_EQ(Stages(*r), (std::vector<std::string>{"stm_read", "embed", "place_recall", "perceive", "guard",
                                                  "store", "total"}));
}

TEST_F(PipelineTest, UnclearEventsAreRefinedWithRetrievedLtmAndStmBeforeTheEvent) {
  auto p = Make(Condition::kStmLtm);
  // Event 1: clear, the worker is at the top of the construction ladder.
  backend_->Perceives(P(Mode::kConstructionLadderDown, 0.9, 0.1, 0.1, 0.9, "top of the construction ladder"));
  auto first = p->Predict(Ev("w1", 10, "I'm climbing down the construction ladder.", 1));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // Event 2: vague and contradictory: clarity 0.3*0.2+0.5*0.2+0.2*0.3 = 0.22 <= 0.36.
  backend_->Perceives(P(Mode::kLevelGround, 0.3, 0.8, 0.8, 0.9));
  backend_->Refines(P(Mode::kConstructionLadderDown, 0.8, 0.2, 0.2, 0.9, "refined: ladder descent"));
  auto r = p->Predict(Ev("w1", 20, "I'm climbing down the construction ladder now.", 1));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->clarity, 0.22, 1e-9);
  EXPECT_NEAR(r->threshold, 0.36, 1e-9);
  EXPECT_TRUE(r->refined);
  EXPECT_EQ(r->final.mode, Mode::kConstructionLadderDown);
  EXPECT_EQ(r->initial.mode, Mode::kLevelGround);
  ASSERT_FALSE(r->retrieved.empty());
  EXPECT_EQ(r->retrieved[0].event.id, first->event_id);
  EXPECT_GT(r->retrieved[0].composite, 0.0);
  EXPECT_EQ(r->llm_tokens, 15 + 27);

  const auto calls = backend_->calls();
  ASSERT_EQ(calls.size(), 3u);
  EXPECT_EQ(calls[2].kind, "refine");
  ASSERT_EQ(calls[2].ltm.size(), r->retrieved.size());
  EXPECT_EQ(calls[2].ltm[0].event.summary, "top of the construction ladder");
  EXPECT_EQ(calls[2].initial.mode, Mode::kLevelGround);
  // STM as it was before this event: only event 1.
  ASSERT_EQ(calls[2].stm.entries.size(), 1u);
  EXPECT_EQ(calls[2].stm.entries[0].event_id, first->event_id);

  // Stored in LTM: the refined mode and summary, the perception's scores.
  auto stored = memory_->GetLtmEvent(r->event_id);
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->mode, Mode::kConstructionLadderDown);
  EXPECT_EQ(stored->summary, "refined: ladder descent");
  EXPECT_DOUBLE_EQ(stored->scores.confidence, 0.3);
  EXPECT_DOUBLE_EQ(stored->scores.discrepancy, 0.8);
  EXPECT_EQ(stored->category, LtmCategory::kSafetyCritical);
  EXPECT_EQ(Stm("w1")[0].mode, Mode::kConstructionLadderDown);
  EXPECT_EQ(Stages(*r), (std::vector<std::string>{"stm_read", "embed", "place_recall", "perceive",
                                                  "ltm_query", "refine", "guard", "store", "total"}));
}

TEST_F(PipelineTest, ThresholdIsPerSessionAndCountsCompletedCycles) {
  auto p = Make(Condition::kStmLtm);
  for (int i = 0; i < 5; ++i) {
    backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
    auto r = p->Predict(Ev("w1", 10.0 + i, "I'm walking."));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_NEAR(r->threshold, 0.35 + 0.01 * i, 1e-12);
  }
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto other = p->Predict(Ev("w2", 10, "I'm walking."));
  ASSERT_TRUE(other.ok());
  EXPECT_DOUBLE_EQ(other->threshold, 0.35);
  // Ending a session clears its STM and the pipeline's counter, as
  // Agent::EndSession does: the cycle starts again.
  ASSERT_TRUE(memory_->ClearSession("w1").ok());
  p->EndSession("w1");
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto again = p->Predict(Ev("w1", 30, "I'm walking."));
  ASSERT_TRUE(again.ok());
  EXPECT_DOUBLE_EQ(again->threshold, 0.35);
}

TEST_F(PipelineTest, TheCycleOfASessionServedElsewhereComesFromItsStm) {
  // Another replica answered this session's first three events (its STM has
  // them); this pipeline has never seen the session.
  for (int i = 0; i < 3; ++i) {
    StmEntry e;
    e.event_id = "elsewhere-" + std::to_string(i);
    e.timestamp = 10.0 + i;
    ASSERT_TRUE(memory_->AppendStm("w1", e).ok());
  }
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto r = p->Predict(Ev("w1", 13.0, "I'm walking."));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->threshold, 0.35 + 0.01 * 3, 1e-12);
  // NoMem reads no STM: its own count only.
  auto nomem = Make(Condition::kNoMem);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto n = nomem->Predict(Ev("w1", 14.0, "I'm walking."));
  ASSERT_TRUE(n.ok());
  EXPECT_DOUBLE_EQ(n->threshold, 0.35);
}

TEST_F(PipelineTest, ClarityEqualToTheThresholdIsRefined) {
  PipelineConfig cfg;
  cfg.threshold_base = Clarity({0.5, 0.5, 0.5, 0.6}, cfg);
  Pipeline p(cfg, backend_, std::make_shared<HashedTextEmbedder>(),
             std::make_shared<ImageDescriptorEmbedder>(), switchable_);
  // clarity == threshold on the first cycle.
  backend_->Perceives(P(Mode::kLevelGround, 0.5, 0.5, 0.5));
  backend_->Refines(P(Mode::kLevelGround, 0.6, 0.5, 0.5));
  auto r = p.Predict(Ev("w1", 10, "hmm"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->refined);
}

TEST_F(PipelineTest, GuardOverridesUnsafeFinalModeAndStmKeepsTheGuardedMode) {
  auto p = Make(Condition::kStmOnly);
  backend_->Perceives(P(Mode::kSittingDown, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kStairAscension, 0.9, 0.1, 0.1));
  ASSERT_TRUE(p->Predict(Ev("w1", 10, "I'm sitting down.")).ok());
  auto r = p->Predict(Ev("w1", 15, "Going up the stairs."));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->guard.overridden);
  ASSERT_TRUE(r->guard.previous_mode.has_value());
  EXPECT_EQ(*r->guard.previous_mode, Mode::kSittingDown);
  EXPECT_EQ(r->guard.original_mode, Mode::kStairAscension);
  EXPECT_EQ(r->final.mode, Mode::kStandingUp);
  EXPECT_FALSE(r->guard.reason.empty());
  EXPECT_EQ(Stm("w1")[0].mode, Mode::kStandingUp);
}

TEST_F(PipelineTest, GuardUsesModeProbabilitiesAndCanBeDisabledPerRequest) {
  auto p = Make(Condition::kStmOnly);
  backend_->Perceives(P(Mode::kConstructionLadderUp, 0.9, 0.1, 0.1));
  Perception unsafe = P(Mode::kLevelGround, 0.6, 0.1, 0.1);
  unsafe.mode_probabilities.assign(12, 0.0);
  unsafe.mode_probabilities[ModeIndex(Mode::kLevelGround)] = 0.6;
  unsafe.mode_probabilities[ModeIndex(Mode::kConstructionLadderUp)] = 0.3;
  unsafe.mode_probabilities[ModeIndex(Mode::kConstructionLadderDown)] = 0.1;
  backend_->Perceives(unsafe);
  backend_->Perceives(unsafe);
  ASSERT_TRUE(p->Predict(Ev("w1", 10, "climbing")).ok());
  auto r = p->Predict(Ev("w1", 12, "walking forward"));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->final.mode, Mode::kConstructionLadderUp);  // most probable allowed
  EXPECT_DOUBLE_EQ(r->final.scores.confidence, 0.3);

  RequestOptions no_guard;
  no_guard.guard_enabled = false;
  auto raw = p->Predict(Ev("w2", 12, "walking forward"), no_guard);
  ASSERT_TRUE(raw.ok());
  EXPECT_FALSE(raw->guard.overridden);
  EXPECT_EQ(raw->final.mode, Mode::kLevelGround);
}

TEST_F(PipelineTest, RequestOptionsOverrideConditionAndNamespace) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  RequestOptions o;
  o.condition = Condition::kNoMem;
  auto r = p->Predict(Ev("w1", 10, "walking"), o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->condition, Condition::kNoMem);
  EXPECT_EQ(LtmEvents(), 0);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  o.condition = Condition::kStmLtm;
  o.ns = "site-b";
  ASSERT_TRUE(p->Predict(Ev("w1", 11, "walking"), o).ok());
  EXPECT_EQ(LtmEvents(), 0);
  auto b = memory_->GetLtmStats("site-b");
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b->size(), 1u);
  EXPECT_EQ((*b)[0].events, 1);
}

TEST_F(PipelineTest, UnreachableStmDegradesToNoMem) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  switchable_->stm_down = true;
  auto r = p->Predict(Ev("w1", 10, "walking"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->degraded);
  EXPECT_NE(r->fallback_reason.find("memory unreachable"), std::string::npos);
  EXPECT_FALSE(r->refined);
  EXPECT_EQ(LtmEvents(), 0);
  EXPECT_TRUE(backend_->calls()[0].stm.entries.empty());
}

TEST_F(PipelineTest, UnreachableLtmDegradesAndSkipsRefinement) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLevelGround, 0.1, 0.9, 0.9));
  switchable_->ltm_down = true;
  auto r = p->Predict(Ev("w1", 10, "hmm"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->degraded);
  EXPECT_FALSE(r->refined);
  EXPECT_EQ(backend_->calls().size(), 1u);
}

TEST_F(PipelineTest, AClosedLtmDatabaseDegrades) {
  auto p = Make(Condition::kStmLtm);
  ASSERT_TRUE(memory_->Close().ok());
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto r = p->Predict(Ev("w1", 10, "walking"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->degraded);
}

TEST_F(PipelineTest, AFailedRefinementKeepsTheInitialPerception) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLowSpace, 0.1, 0.9, 0.9));
  backend_->Refines(Unavailable("LLM down"));
  auto r = p->Predict(Ev("w1", 10, "hmm"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->refined);
  EXPECT_EQ(r->final.mode, Mode::kLowSpace);
  EXPECT_NE(r->fallback_reason.find("refinement failed"), std::string::npos);
  EXPECT_NE(r->fallback_reason.find("LLM down"), std::string::npos);
  EXPECT_EQ(LtmEvents(), 1);
}

TEST_F(PipelineTest, RejectsBadInputAndInvalidBackendOutput) {
  auto p = Make(Condition::kStmLtm);
  auto r = p->Predict(Ev("w1", 10, "   "));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().message(), "command is empty");
  Event no_frames = Ev("w1", 10, "walking");
  no_frames.frames = Frames{};
  EXPECT_NE(p->Predict(no_frames).status().message().find("frame 1 of 9 is missing"), std::string::npos);
  EXPECT_EQ(p->Predict(Ev("bad session", 10, "walking")).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(backend_->calls().empty());

  Perception bad = P(Mode::kLevelGround, 0.9, 0.1, 0.1);
  bad.scores.importance = 7;
  backend_->Perceives(bad);
  auto v = p->Predict(Ev("w1", 10, "walking"));
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(v.status().message().find("importance is 7, outside [0,1]"), std::string::npos)
      << v.status().message();
  EXPECT_TRUE(Stm("w1").empty());
}

TEST_F(PipelineTest, MemoryConditionsNeedAMemoryBackend) {
  PipelineConfig cfg;
  Pipeline p(cfg, backend_, nullptr, nullptr, nullptr);
  auto r = p.Predict(Ev("w1", 10, "walking"));
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  RequestOptions o;
  o.condition = Condition::kNoMem;
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  EXPECT_TRUE(p.Predict(Ev("w1", 10, "walking"), o).ok());
}

TEST_F(PipelineTest, OutOfOrderTimestampsAreRejectedByStm) {
  auto p = Make(Condition::kStmOnly);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  ASSERT_TRUE(p->Predict(Ev("w1", 20, "walking")).ok());
  auto r = p->Predict(Ev("w1", 10, "walking"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(PipelineTest, AnEventOlderThanItsSessionIsRefusedBeforeAnyWork) {
  auto p = Make(Condition::kStmLtm);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  ASSERT_TRUE(p->Predict(Ev("w1", 20, "walking")).ok());
  const std::size_t calls = backend_->calls().size();
  const std::int64_t ltm = LtmEvents();
  // Earlier than the session's newest event (20 s): refused right after the
  // STM read, so the backend is never asked and LTM is neither queried
  // (reinforcing its hits) nor written.
  auto r = p->Predict(Ev("w1", 10, "walking"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("goes backwards"), std::string::npos) << r.status().message();
  EXPECT_EQ(backend_->calls().size(), calls);
  EXPECT_EQ(LtmEvents(), ltm);
  ASSERT_EQ(Stm("w1").size(), 1U);
  // The same time as the newest is not backwards.
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  EXPECT_TRUE(p->Predict(Ev("w1", 20, "walking")).ok());
}

TEST_F(PipelineTest, GeneratesUniqueEventIdsAndKeepsGivenOnes) {
  auto p = Make(Condition::kNoMem);
  std::set<std::string> ids;
  for (int i = 0; i < 20; ++i) {
    backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
    auto r = p->Predict(Ev("w1", i, "walking"));
    ASSERT_TRUE(r.ok());
    ids.insert(r->event_id);
  }
  EXPECT_EQ(ids.size(), 20u);
  backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  Event e = Ev("w1", 30, "walking");
  e.event_id = "my-event-1";
  EXPECT_EQ(p->Predict(e)->event_id, "my-event-1");
}

TEST_F(PipelineTest, ConcurrentSessionsDoNotInterfere) {
  auto p = Make(Condition::kStmOnly);
  for (int i = 0; i < 40; ++i) backend_->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10; ++i) {
        if (p->Predict(Ev("w" + std::to_string(t), 10.0 + i, "walking")).ok()) ++ok;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), 40);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(Stm("w" + std::to_string(t)).size(), 10u);
}

}  // namespace
}  // namespace locomem::agent
