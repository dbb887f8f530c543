// The inputs kept beside decision records (real SQLite files): which answers
// keep them, written with their record (and event) in one transaction, read
// back, pruned by age and by size while the records and their chain stay.
#include "locomem/memory/decision_inputs.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <memory>
#include <string>

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/stored_model.h"
#include "support/sqlite_edit.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::ExecSql;
using testing::MakeEvent;
using testing::TempDir;

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

DecisionRecord Answer(const std::string& event_id, double t, Mode mode = Mode::kLevelGround,
                      std::string grid = std::string(1000, 'g')) {
  DecisionRecord r;
  r.event_id = event_id;
  r.session_id = "w1";
  r.ns = "site";
  r.capture_time = t;
  r.original_mode = mode;
  r.final_mode = mode;
  r.guard = GuardAction::kAllowed;
  auto kept = std::make_shared<DecisionInputs>();
  kept->grid = std::move(grid);
  r.inputs = std::move(kept);
  return r;
}

TEST(KeepInputsPolicy, SafetyCriticalKeepsHazardsAndWhatTheGuardChanged) {
  DecisionRecord walk = Answer("a", 1.0);
  DecisionRecord ladder = Answer("b", 2.0, Mode::kConstructionLadderDown);
  DecisionRecord proposed = Answer("c", 3.0);
  proposed.original_mode = Mode::kVerticalLadderDown;  // the model said ladder down, the answer is walking
  DecisionRecord vetoed = Answer("d", 4.0);
  vetoed.guard = GuardAction::kConservative;
  EXPECT_FALSE(KeepsInputs(KeepInputs::kSafetyCritical, walk));
  EXPECT_TRUE(KeepsInputs(KeepInputs::kSafetyCritical, ladder));
  EXPECT_TRUE(KeepsInputs(KeepInputs::kSafetyCritical, proposed));
  EXPECT_TRUE(KeepsInputs(KeepInputs::kSafetyCritical, vetoed));
  EXPECT_TRUE(KeepsInputs(KeepInputs::kAll, walk));
  EXPECT_FALSE(KeepsInputs(KeepInputs::kNone, ladder));
  for (const KeepInputs p : {KeepInputs::kNone, KeepInputs::kSafetyCritical, KeepInputs::kAll})
    EXPECT_EQ(KeepInputsFromName(KeepInputsName(p)), p);
  EXPECT_FALSE(KeepInputsFromName("some").has_value());
}

TEST(DecisionInputs, AreStoredWithTheirRecordAndEventAndReadBack) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 0), Mode::kConstructionLadderDown, 1.0);
    e.id = "with-event";
    DecisionRecord r = Answer("with-event", 1.0, Mode::kConstructionLadderDown, "\xff\xd8 a grid");
    auto audio = std::make_shared<DecisionInputs>(*r.inputs);
    audio->audio = "RIFF audio";
    r.inputs = audio;
    ASSERT_TRUE((*store)->AddWithDecision(e, r).ok());
    DecisionRecord alone = Answer("alone", 2.0);
    ASSERT_TRUE((*store)->AddDecision(alone).ok());
    DecisionRecord none = Answer("none", 3.0);
    none.inputs = nullptr;
    ASSERT_TRUE((*store)->AddDecision(none).ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto kept = (*log)->Inputs("site", "with-event");
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->grid, "\xff\xd8 a grid");
  EXPECT_EQ(kept->audio, "RIFF audio");
  EXPECT_EQ((*log)->Inputs("site", "alone")->grid.size(), 1000u);
  EXPECT_EQ((*log)->Inputs("site", "none").status().code(), StatusCode::kNotFound);
  EXPECT_EQ((*log)->Inputs("other", "alone").status().code(), StatusCode::kNotFound);
  EXPECT_FALSE((*log)->Verify("")->first_break.has_value());
}

TEST(DecisionInputs, ArePrunedByAgeThenBySizeOldestFirstAndTheRecordsStay) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    for (int i = 1; i <= 5; ++i) {
      DecisionRecord r = Answer("e" + std::to_string(i), i);
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
  }
  // e1 was stored 40 days ago; the others in the order written.
  ExecSql(path, "UPDATE decision_inputs SET stored_at = stored_at - 40 * 86400 WHERE event_id = 'e1'");
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok());
  InputRetention retention;
  retention.retention_days = 30;
  retention.max_bytes = 2500;  // room for two of the four left
  auto pruned = (*log)->PruneInputs(retention, Now());
  ASSERT_TRUE(pruned.ok()) << pruned.status().ToString();
  EXPECT_EQ(pruned->by_age, 1);
  EXPECT_EQ(pruned->by_size, 2);
  EXPECT_EQ(pruned->bytes, 3000);
  EXPECT_EQ(pruned->kept, 2);
  EXPECT_EQ(pruned->kept_bytes, 2000);
  for (const char* gone : {"e1", "e2", "e3"})
    EXPECT_EQ((*log)->Inputs("site", gone).status().code(), StatusCode::kNotFound) << gone;
  for (const char* left : {"e4", "e5"}) EXPECT_TRUE((*log)->Inputs("site", left).ok()) << left;
  // The records and their chain are untouched.
  auto report = (*log)->Verify("site");
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->first_break.has_value());
  EXPECT_EQ(report->records, 5);
  // A second pass has nothing to do.
  EXPECT_EQ((*log)->PruneInputs(retention, Now())->by_size, 0);
}

TEST(DecisionFeedback, IsLinkedToTheEventsNewestRecordAndReadBackInOrder) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    for (const char* id : {"e1", "e2", "e2"}) {  // e2 answered twice: its newest record is seq 3
      DecisionRecord r = Answer(id, 1.0);
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok());
  for (const Mode m : {Mode::kStairDescension, Mode::kLowSpace}) {
    DecisionFeedback f;
    f.ns = "site";
    f.event_id = "e2";
    f.confirmed_mode = m;
    f.principal = "supervisor";
    f.at = m == Mode::kStairDescension ? 10.0 : 20.0;
    ASSERT_TRUE((*log)->AddFeedback(f).ok());
    EXPECT_EQ(f.decision_seq, 3);
    EXPECT_EQ(f.decision_sha256.size(), 64u);
  }
  DecisionFeedback orphan;
  orphan.ns = "site";
  orphan.event_id = "never-answered";
  EXPECT_EQ((*log)->AddFeedback(orphan).code(), StatusCode::kNotFound);
  auto feedback = (*log)->FeedbackOf("site", "e2");
  ASSERT_TRUE(feedback.ok());
  ASSERT_EQ(feedback->size(), 2u);
  EXPECT_EQ((*feedback)[0].confirmed_mode, Mode::kStairDescension);
  EXPECT_EQ((*feedback)[1].confirmed_mode, Mode::kLowSpace);
  EXPECT_EQ((*feedback)[1].principal, "supervisor");
  EXPECT_TRUE((*log)->FeedbackOf("site", "e1")->empty());
  // Feedback is beside the chain, not in it.
  EXPECT_FALSE((*log)->Verify("site")->first_break.has_value());
}

TEST(DecisionInputs, AVersionFourFileGainsTheTableWhenOpened) {
  TempDir dir;
  const std::string path = dir.File("v4.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    DecisionRecord r = Answer("old", 1.0);
    r.inputs = nullptr;
    ASSERT_TRUE((*store)->AddDecision(r).ok());
  }
  ExecSql(path,
          "DROP TABLE decision_inputs; DROP TABLE decision_feedback; DROP TABLE decision_configs; "
          "DROP INDEX decisions_by_principal; ALTER TABLE decisions DROP COLUMN principal; "
          "UPDATE schema_version SET version = 4;");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    DecisionRecord r = Answer("new", 2.0);
    ASSERT_TRUE((*store)->AddDecision(r).ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok());
  EXPECT_TRUE((*log)->Inputs("site", "new").ok());
  EXPECT_EQ((*log)->Verify("site")->records, 2);
}

TEST(DecisionInputs, KeepTheirReplayContextAndTheStoreKeepsConfigsAndModelsByTheirIds) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  std::string first_model_id;
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    DecisionRecord r = Answer("with-context", 1.0);
    auto kept = std::make_shared<DecisionInputs>(*r.inputs);
    kept->context = R"({"version":1})";
    r.inputs = kept;
    ASSERT_TRUE((*store)->AddDecision(r).ok());
    StoredModel m;
    m.ns = "site";
    m.body = "model one";
    auto one = (*store)->PutModel(m);
    ASSERT_TRUE(one.ok()) << one.status().ToString();
    first_model_id = one->id;
    m.body = "model two";
    ASSERT_TRUE((*store)->PutModel(m).ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto kept = (*log)->Inputs("site", "with-context");
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->context, R"({"version":1})");
  EXPECT_EQ(kept->bytes(), static_cast<std::int64_t>(1000 + kept->context.size()));
  // Every model version stays readable by the id a record names.
  auto model = (*log)->Model("site", first_model_id);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->body, "model one");
  EXPECT_EQ(model->version, 1);
  EXPECT_EQ((*log)->Model("other", first_model_id).status().code(), StatusCode::kNotFound);
  // A configuration is kept once under its hash.
  ASSERT_TRUE((*log)->PutConfig("abc", "agent:\n  backend: local\n").ok());
  ASSERT_TRUE((*log)->PutConfig("abc", "something else").ok());
  EXPECT_EQ((*log)->Config("abc").value(), "agent:\n  backend: local\n");
  EXPECT_EQ((*log)->Config("def").status().code(), StatusCode::kNotFound);
}

TEST(DecisionInputs, AVersionFiveFileGainsTheReplayContextWhenOpened) {
  TempDir dir;
  const std::string path = dir.File("v5.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    DecisionRecord r = Answer("old", 1.0);
    ASSERT_TRUE((*store)->AddDecision(r).ok());
  }
  ExecSql(path,
          "ALTER TABLE decision_inputs DROP COLUMN context; DROP TABLE decision_configs; "
          "DROP INDEX decisions_by_principal; ALTER TABLE decisions DROP COLUMN principal; "
          "UPDATE schema_version SET version = 5;");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    DecisionRecord r = Answer("new", 2.0);
    auto kept = std::make_shared<DecisionInputs>(*r.inputs);
    kept->context = "ctx";
    r.inputs = kept;
    ASSERT_TRUE((*store)->AddDecision(r).ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok());
  EXPECT_EQ((*log)->Inputs("site", "old")->context, "") << "inputs kept before have no context";
  EXPECT_EQ((*log)->Inputs("site", "new")->context, "ctx");
  EXPECT_TRUE((*log)->PutConfig("h", "text").ok());
  EXPECT_EQ((*log)->Verify("site")->records, 2);
}

}  // namespace
}  // namespace locomem::memory
