// Decision records written by the pipeline (docs/DECISIONS.md): the real
// local backend or a scripted one, the real EmbeddedMemory on a temp SQLite
// file, the records read back from that file by the DecisionLog.
#include <gtest/gtest.h>

#include "locomem/agent/embedders.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/pipeline.h"
#include "locomem/memory/decision_log.h"
#include "pipeline_support.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using testing::P;
using testing::ScriptedBackend;

class PipelineDecisionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    memory_ = testing::OpenMemory(dir_.file("ltm.db"));
    ASSERT_NE(memory_, nullptr);
    recorder_ = memory::MakeLtmDecisionRecorder(memory_->ltm());
  }
  std::unique_ptr<Pipeline> Make(Condition c, std::shared_ptr<PerceptionBackend> backend) {
    PipelineConfig cfg;
    cfg.condition = c;
    cfg.ns = "site-a";
    return std::make_unique<Pipeline>(cfg, std::move(backend), std::make_shared<HashedTextEmbedder>(),
                                      std::make_shared<ImageDescriptorEmbedder>(), memory_);
  }
  RequestOptions Options() const {
    RequestOptions o;
    o.decisions = recorder_;
    o.decision_context.principal = "gateway-a";
    o.decision_context.received_at = 1.75e9;
    o.decision_context.grid_sha256 = std::string(64, 'b');
    o.decision_context.config_hash = "cfg-1234";
    o.decision_context.config_version = "test";
    return o;
  }
  static Event Ev(const std::string& session, double ts, const std::string& command, int seed = 0) {
    Event e;
    e.session_id = session;
    e.timestamp = ts;
    e.command = command;
    e.frames = testing::SyntheticFrames(seed);
    return e;
  }
  std::unique_ptr<memory::DecisionLog> Log() {
    auto log = memory::OpenSqliteDecisionLog(dir_.file("ltm.db"));
    EXPECT_TRUE(log.ok()) << log.status().ToString();
    return log.ok() ? std::move(log).value() : nullptr;
  }

  testing::TempDir dir_;
  std::shared_ptr<memory::EmbeddedMemory> memory_;
  std::shared_ptr<memory::DecisionRecorder> recorder_;
};

TEST_F(PipelineDecisionsTest, StmLtmRecordsHoldTheEvidenceOutcomeAndVersions) {
  auto p = Make(Condition::kStmLtm, local::MakeLocalBackend());
  std::vector<PredictionResult> results;
  const char* commands[] = {"I'm walking forward", "climbing down the ladder now", "going up"};
  for (int i = 0; i < 3; ++i) {
    auto r = p->Predict(Ev("w1", 10.0 + i, commands[i], i), Options());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->decision_sha256.size(), 64u);
    results.push_back(std::move(r).value());
  }
  auto log = Log();
  ASSERT_NE(log, nullptr);
  for (const auto& r : results) {
    auto rec = log->Get("site-a", r.event_id);
    ASSERT_TRUE(rec.ok()) << rec.status().ToString();
    EXPECT_EQ(rec->record_sha256, r.decision_sha256);
    EXPECT_EQ(rec->session_id, "w1");
    EXPECT_EQ(rec->principal, "gateway-a");
    EXPECT_EQ(rec->capture_time, r.timestamp);
    EXPECT_EQ(rec->received_at, 1.75e9);
    EXPECT_GE(rec->answered_at, rec->received_at);
    EXPECT_EQ(rec->grid_sha256, std::string(64, 'b'));
    EXPECT_EQ(rec->input, memory::CommandInput::kText);
    EXPECT_EQ(rec->condition, memory::DecisionCondition::kStmLtm);
    EXPECT_EQ(rec->final_mode, r.final.mode);
    EXPECT_EQ(rec->original_mode, r.guard.original_mode);
    EXPECT_EQ(rec->refined, r.refined);
    EXPECT_EQ(rec->backend, "local");
    EXPECT_EQ(rec->model_id, "local");
    EXPECT_FALSE(rec->calibration_model_id.empty());
    EXPECT_EQ(rec->config_hash, "cfg-1234");
    // Every source of the fusion, the answer's distribution last.
    ASSERT_GE(rec->evidence.size(), 6u);
    EXPECT_EQ(rec->evidence.front().source, memory::EvidenceSource::kCommand);
    EXPECT_EQ(rec->evidence.back().source, memory::EvidenceSource::kFused);
    ASSERT_EQ(r.final.mode_probabilities.size(), 12u);
    if (!r.guard.overridden) {
      EXPECT_DOUBLE_EQ(rec->final_probability,
                       r.final.mode_probabilities[static_cast<std::size_t>(ModeIndex(r.final.mode))]);
    }
    bool perceive_timed = false;
    for (const auto& t : rec->timings) perceive_timed |= t.stage == "perceive";
    EXPECT_TRUE(perceive_timed);
  }
  // The first event had no previous mode to judge against; the later ones did.
  EXPECT_EQ(log->Get("site-a", results[0].event_id)->guard, memory::GuardAction::kNotRun);
  EXPECT_NE(log->Get("site-a", results[2].event_id)->guard, memory::GuardAction::kNotRun);
  auto report = log->Verify("");
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->records, 3);
  EXPECT_FALSE(report->first_break.has_value());
}

TEST_F(PipelineDecisionsTest, NoMemAndStmOnlyEventsAreRecordedAloneWithTheGuardsVerdict) {
  auto scripted = std::make_shared<ScriptedBackend>();
  auto p = Make(Condition::kStmOnly, scripted);
  scripted->Perceives(P(Mode::kConstructionLadderUp, 0.95, 0.1, 0.1));
  Perception su = P(Mode::kStandingUp, 0.93, 0.5, 0.5);
  su.mode_probabilities.assign(12, 0.0);
  su.mode_probabilities[ModeIndex(Mode::kStandingUp)] = 0.92;
  su.mode_probabilities[ModeIndex(Mode::kConstructionLadderUp)] = 0.06;
  su.mode_probabilities[ModeIndex(Mode::kConstructionLadderDown)] = 0.02;
  scripted->Perceives(su);
  ASSERT_TRUE(p->Predict(Ev("conf", 10, "I'm climbing this construction ladder."), Options()).ok());
  auto r = p->Predict(Ev("conf", 15, "Standing up."), Options());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->guard.needs_confirmation);
  // NoMem (by request) writes nothing to memory but its record.
  auto nomem = Make(Condition::kNoMem, scripted);
  scripted->Perceives(P(Mode::kLevelGround, 0.9, 0.1, 0.1));
  auto n = nomem->Predict(Ev("other", 20, "walking"), Options());
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(n->decision_sha256.size(), 64u);

  auto log = Log();
  ASSERT_NE(log, nullptr);
  auto rec = log->Get("site-a", r->event_id);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->condition, memory::DecisionCondition::kStmOnly);
  EXPECT_EQ(rec->guard, memory::GuardAction::kConservative);
  EXPECT_EQ(rec->original_mode, Mode::kStandingUp);
  EXPECT_EQ(rec->previous_mode, Mode::kConstructionLadderUp);
  EXPECT_EQ(rec->final_mode, Mode::kConstructionLadderDown);
  EXPECT_TRUE(rec->needs_confirmation);
  EXPECT_DOUBLE_EQ(rec->final_probability, 0.02);
  EXPECT_TRUE(rec->evidence.empty());  // the scripted backend gives no sources
  EXPECT_EQ(rec->backend, "scripted");
  auto nrec = log->Get("site-a", n->event_id);
  ASSERT_TRUE(nrec.ok());
  EXPECT_EQ(nrec->condition, memory::DecisionCondition::kNoMem);

  memory::DecisionQuery q;
  q.ns = "site-a";
  q.needs_confirmation = true;
  auto flagged = log->List(q);
  ASSERT_TRUE(flagged.ok());
  ASSERT_EQ(flagged->records.size(), 1u);
  EXPECT_EQ(flagged->records[0].event_id, r->event_id);
  EXPECT_EQ(log->Verify("site-a")->records, 3);
}

TEST_F(PipelineDecisionsTest, ARefusedEventLeavesNoRecord) {
  auto p = Make(Condition::kStmLtm, local::MakeLocalBackend());
  Event e = Ev("w1", 10, "I'm walking forward");
  e.event_id = "fixed-id";
  ASSERT_TRUE(p->Predict(e, Options()).ok());
  Event again = Ev("w1", 11, "I'm walking forward", 1);
  again.event_id = "fixed-id";
  EXPECT_EQ(p->Predict(again, Options()).status().code(), StatusCode::kAlreadyExists);
  auto log = Log();
  ASSERT_NE(log, nullptr);
  EXPECT_EQ(log->Get("site-a", "fixed-id")->capture_time, 10.0);
  EXPECT_EQ(log->Verify("")->records, 1);
}

TEST_F(PipelineDecisionsTest, WithoutARecorderNothingIsRecorded) {
  auto p = Make(Condition::kStmLtm, local::MakeLocalBackend());
  auto r = p->Predict(Ev("w1", 10, "I'm walking forward"));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->decision_sha256.empty());
  EXPECT_FALSE(r->evidence.empty());  // the result still carries the evidence
  EXPECT_EQ(Log()->Verify("")->records, 0);
}

}  // namespace
}  // namespace locomem::agent
