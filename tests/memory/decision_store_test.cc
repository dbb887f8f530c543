// Decision records in the LTM SQLite file (real files): written in the same
// transaction as their event, chained per namespace, read back by the log,
// and every tampering the chain must reveal (the file is edited directly).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <thread>
#include <vector>

#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"
#include "support/sqlite_edit.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::ExecSql;
using testing::MakeEvent;
using testing::TempDir;

DecisionRecord Record(const std::string& event_id, const std::string& session, double t,
                      Mode mode = Mode::kLevelGround) {
  DecisionRecord r;
  r.event_id = event_id;
  r.session_id = session;
  r.principal = "gateway-a";
  r.capture_time = t;
  r.received_at = 1.7e9 + t;
  r.answered_at = 1.7e9 + t + 0.004;
  r.command = "I'm walking forward";
  r.grid_sha256 = std::string(64, 'a');
  r.condition = DecisionCondition::kStmLtm;
  SourceDistribution fused;
  fused.source = EvidenceSource::kFused;
  fused.p.fill(0.05);
  fused.p[static_cast<std::size_t>(ModeIndex(mode))] = 0.45;
  r.evidence.push_back(fused);
  r.guard = GuardAction::kAllowed;
  r.original_mode = mode;
  r.final_mode = mode;
  r.final_probability = 0.45;
  r.timings = {{"perceive", 1.25}, {"guard", 0.01}};
  r.backend = "local";
  r.model_id = "local";
  r.calibration_model_id = "fusion-cold";
  return r;
}

/// A closed file holding five chained records of namespace "site" (events e1..e5).
void WriteFive(const std::string& path) {
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  for (int i = 1; i <= 5; ++i) {
    LtmEvent e = MakeEvent("site", Axis(4, i), Axis(4, i), Mode::kLevelGround, i);
    e.id = "e" + std::to_string(i);
    e.session_id = "w1";
    DecisionRecord r = Record(e.id, "w1", i);
    auto added = (*store)->AddWithDecision(e, r);
    ASSERT_TRUE(added.ok()) << added.status().ToString();
    EXPECT_EQ(r.seq, i);
    EXPECT_EQ(r.ns, "site");
  }
  ASSERT_TRUE((*store)->Close().ok());
}

ChainReport VerifyFile(const std::string& path) {
  auto log = OpenSqliteDecisionLog(path);
  EXPECT_TRUE(log.ok()) << log.status().ToString();
  auto report = (*log)->Verify("");
  EXPECT_TRUE(report.ok()) << report.status().ToString();
  return *report;
}

TEST(DecisionCodec, BodyIsCanonicalAndRoundTrips) {
  DecisionRecord r = Record("e1", "w1", 12.5, Mode::kStairDescension);
  r.previous_mode = Mode::kLevelGround;
  r.revisions.push_back({Mode::kStairAscension, 0.7, 1.7e9 + 20, "openai"});
  r.input = CommandInput::kSpeech;
  r.transcript = "i'm going down the stairs";
  r.asr_confidence = 0.62;
  const std::string body = CanonicalDecisionBody(r);
  auto back = ParseDecisionBody(body);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(CanonicalDecisionBody(*back), body);
  EXPECT_EQ(back->final_mode, Mode::kStairDescension);
  EXPECT_EQ(back->previous_mode, Mode::kLevelGround);
  ASSERT_EQ(back->revisions.size(), 1u);
  EXPECT_EQ(back->revisions[0].backend, "openai");
  EXPECT_EQ(back->input, CommandInput::kSpeech);
  ASSERT_EQ(back->evidence.size(), 1u);
  EXPECT_EQ(back->evidence[0].p, r.evidence[0].p);
  EXPECT_EQ(ChainSha256(kGenesisSha256, body), ChainSha256(kGenesisSha256, CanonicalDecisionBody(*back)));
  EXPECT_EQ(ParseDecisionBody("{\"seq\":1}").status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(ParseDecisionBody("not json").status().code(), StatusCode::kDataLoss);
}

TEST(DecisionStore, RecordsChainPerNamespaceAndReadBack) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    LtmEvent e = MakeEvent("", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 1.0);
    e.id = "e1";
    DecisionRecord r1 = Record("e1", "w1", 1.0);
    ASSERT_TRUE((*store)->AddWithDecision(e, r1).ok());
    EXPECT_EQ(r1.ns, kDefaultNamespace);
    EXPECT_EQ(r1.seq, 1);
    EXPECT_EQ(r1.prev_sha256, kGenesisSha256);
    // A record of an event that wrote nothing to LTM (NoMem) chains on.
    DecisionRecord r2 = Record("e2", "w1", 2.0, Mode::kSittingDown);
    r2.condition = DecisionCondition::kNoMem;
    ASSERT_TRUE((*store)->AddDecision(r2).ok());
    EXPECT_EQ(r2.seq, 2);
    EXPECT_EQ(r2.prev_sha256, r1.record_sha256);
    // Another namespace starts its own chain.
    DecisionRecord other = Record("x1", "w9", 1.0);
    other.ns = "other";
    ASSERT_TRUE((*store)->AddDecision(other).ok());
    EXPECT_EQ(other.seq, 1);
    ASSERT_TRUE((*store)->Close().ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  auto got = (*log)->Get("default", "e2");
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->final_mode, Mode::kSittingDown);
  EXPECT_EQ(got->condition, DecisionCondition::kNoMem);
  EXPECT_EQ(got->principal, "gateway-a");
  EXPECT_EQ((*log)->Get("other", "e2").status().code(), StatusCode::kNotFound);

  DecisionQuery q;
  q.ns = "default";
  q.mode = Mode::kSittingDown;
  auto page = (*log)->List(q);
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->records.size(), 1u);
  EXPECT_EQ(page->records[0].event_id, "e2");

  const ChainReport report = VerifyFile(path);
  EXPECT_EQ(report.records, 3);
  EXPECT_EQ(report.namespaces, 2);
  EXPECT_FALSE(report.first_break.has_value());
}

// A gateway's list: only its principal's records, paged within them; each
// record read carries its body as stored, which its hash covers.
TEST(DecisionStore, ListsOnePrincipalsRecordsWithTheirStoredBodies) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    for (int i = 1; i <= 6; ++i) {
      DecisionRecord r = Record("e" + std::to_string(i), i <= 3 ? "w1" : "w2", i);
      r.principal = i % 2 == 0 ? "gateway-b" : "gateway-a";
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
    ASSERT_TRUE((*store)->Close().ok());
  }
  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  DecisionQuery q;
  q.ns = "default";
  q.principal = "gateway-b";
  q.limit = 2;
  auto first = (*log)->List(q);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_EQ(first->records.size(), 2u);
  EXPECT_EQ(first->records[0].event_id, "e2");
  EXPECT_EQ(first->records[1].event_id, "e4");
  ASSERT_GT(first->next_seq, 0);
  q.after_seq = first->next_seq;
  auto rest = (*log)->List(q);
  ASSERT_TRUE(rest.ok());
  ASSERT_EQ(rest->records.size(), 1u);
  EXPECT_EQ(rest->records[0].event_id, "e6");
  EXPECT_EQ(rest->next_seq, 0);
  // With the session index too.
  q.after_seq = 0;
  q.session_id = "w1";
  auto w1 = (*log)->List(q);
  ASSERT_TRUE(w1.ok());
  ASSERT_EQ(w1->records.size(), 1u);
  EXPECT_EQ(w1->records[0].event_id, "e2");
  for (const auto& r : first->records) {
    EXPECT_EQ(r.stored_body, CanonicalDecisionBody(r));
    EXPECT_EQ(ChainSha256(r.prev_sha256, r.stored_body), r.record_sha256);
  }
  auto got = (*log)->Get("default", "e3");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(ChainSha256(got->prev_sha256, got->stored_body), got->record_sha256);
}

TEST(DecisionStore, RefusedEventLeavesNoRecord) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok());
  LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 1.0);
  e.id = "e1";
  DecisionRecord r = Record("e1", "w1", 1.0);
  ASSERT_TRUE((*store)->AddWithDecision(e, r).ok());
  // The duplicate id is refused: its record must not be written either.
  DecisionRecord again = Record("e1", "w1", 2.0, Mode::kSittingDown);
  EXPECT_EQ((*store)->AddWithDecision(e, again).status().code(), StatusCode::kAlreadyExists);
  // A foreign embedding size fails inside the group write (after the queue).
  LtmEvent wide = MakeEvent("site", Axis(8, 0), Axis(8, 0), Mode::kLevelGround, 3.0);
  wide.id = "e3";
  DecisionRecord wide_record = Record("e3", "w1", 3.0);
  EXPECT_FALSE((*store)->AddWithDecision(wide, wide_record).ok());
  DecisionRecord mismatched = Record("other-id", "w1", 4.0);
  LtmEvent e4 = MakeEvent("site", Axis(4, 1), Axis(4, 1), Mode::kLevelGround, 4.0);
  e4.id = "e4";
  EXPECT_EQ((*store)->AddWithDecision(e4, mismatched).status().code(), StatusCode::kFailedPrecondition);
  // The chain continues from the one stored record.
  DecisionRecord next = Record("e5", "w1", 5.0);
  next.ns = "site";
  ASSERT_TRUE((*store)->AddDecision(next).ok());
  EXPECT_EQ(next.seq, 2);
  EXPECT_EQ(next.prev_sha256, r.record_sha256);
  ASSERT_TRUE((*store)->Close().ok());
  EXPECT_EQ(VerifyFile(path).records, 2);
}

TEST(DecisionStore, ConcurrentWritersShareTheGroupCommitAndOneChain) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        for (int i = 0; i < 25; ++i) {
          const std::string id = "t" + std::to_string(t) + "-" + std::to_string(i);
          LtmEvent e = MakeEvent("site", Axis(4, i), Axis(4, t), Mode::kLevelGround, i);
          e.id = id;
          DecisionRecord r = Record(id, "w" + std::to_string(t), i);
          if (i % 2 == 0) {
            EXPECT_TRUE((*store)->AddWithDecision(e, r).ok());
          } else {
            r.ns = "site";
            EXPECT_TRUE((*store)->AddDecision(r).ok());
          }
        }
      });
    }
    for (auto& th : threads) th.join();
    ASSERT_TRUE((*store)->Close().ok());
  }
  const ChainReport report = VerifyFile(path);
  EXPECT_EQ(report.records, 100);
  EXPECT_FALSE(report.first_break.has_value());
  auto log = OpenSqliteDecisionLog(path);
  DecisionQuery q;
  q.ns = "site";
  q.session_id = "w2";
  q.from = 10.0;
  q.to = 20.0;
  q.limit = 4;
  auto page = (*log)->List(q);
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->records.size(), 4u);
  EXPECT_NE(page->next_seq, 0);
  q.after_seq = page->next_seq;
  q.limit = 100;
  auto rest = (*log)->List(q);
  ASSERT_TRUE(rest.ok());
  EXPECT_EQ(page->records.size() + rest->records.size(), 10u);
  EXPECT_EQ(rest->next_seq, 0);
  for (const auto& r : rest->records) EXPECT_EQ(r.session_id, "w2");
}

TEST(DecisionChain, NamesAnEditedRecord) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  WriteFive(path);
  ASSERT_FALSE(VerifyFile(path).first_break.has_value());
  // The final mode changed in the body (and its column), hashes untouched.
  ExecSql(path,
          "UPDATE decisions SET body = replace(body, '\"final_mode\":\"Level-Ground Navigation\"', "
          "'\"final_mode\":\"Sitting Down\"'), final_mode = 7 WHERE seq = 3");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 3);
  EXPECT_EQ(report.first_break->event_id, "e3");
  EXPECT_NE(report.first_break->reason.find("edited"), std::string::npos) << report.first_break->reason;
  EXPECT_EQ(report.records, 2);
}

TEST(DecisionChain, NamesAnEditedColumn) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  WriteFive(path);
  ExecSql(path, "UPDATE decisions SET needs_confirmation = 1 WHERE seq = 2");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 2);
  EXPECT_NE(report.first_break->reason.find("needs_confirmation"), std::string::npos);
}

TEST(DecisionChain, NamesTheLinkAfterADeletedRecord) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  WriteFive(path);
  ExecSql(path, "DELETE FROM decisions WHERE seq = 2");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 3);
  EXPECT_EQ(report.first_break->event_id, "e3");
  EXPECT_NE(report.first_break->reason.find("deleted"), std::string::npos) << report.first_break->reason;
}

TEST(DecisionChain, NamesReorderedRecords) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  WriteFive(path);
  // Swap the positions of records 2 and 4.
  ExecSql(path,
          "UPDATE decisions SET seq = -2 WHERE seq = 2; UPDATE decisions SET seq = 2 WHERE seq = 4; "
          "UPDATE decisions SET seq = 4 WHERE seq = -2;");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 2);
  EXPECT_EQ(report.first_break->event_id, "e4");
  EXPECT_NE(report.first_break->reason.find("moved"), std::string::npos) << report.first_break->reason;
}

TEST(DecisionChain, NamesReorderedRecordsWithRewrittenSequenceNumbers) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  WriteFive(path);
  // A careful forger also rewrites the seq inside the bodies: the hashes no longer match.
  ExecSql(path,
          "UPDATE decisions SET seq = -2, body = replace(body, '\"seq\":2', '\"seq\":4') WHERE seq = 2;"
          "UPDATE decisions SET seq = 2, body = replace(body, '\"seq\":4', '\"seq\":2') WHERE seq = 4;"
          "UPDATE decisions SET seq = 4 WHERE seq = -2;");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 2);
  EXPECT_EQ(report.first_break->event_id, "e4");
}

TEST(DecisionStore, AVersionThreeFileGainsTheTableWhenOpened) {
  TempDir dir;
  const std::string path = dir.File("v3.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 1.0);
    e.id = "old";
    ASSERT_TRUE((*store)->Add(e).ok());
  }
  ExecSql(path,
          "DROP TABLE decision_inputs; DROP TABLE decision_feedback; DROP TABLE decision_configs; DROP TABLE "
          "decisions; UPDATE "
          "schema_version SET version = 3;");
  EXPECT_EQ(OpenSqliteDecisionLog(path).status().code(), StatusCode::kFailedPrecondition);
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    EXPECT_TRUE((*store)->Get("old").ok());
    DecisionRecord r = Record("new", "w1", 2.0);
    r.ns = "site";
    ASSERT_TRUE((*store)->AddDecision(r).ok());
    EXPECT_EQ(r.seq, 1);
  }
  EXPECT_EQ(VerifyFile(path).records, 1);
}

TEST(DecisionStore, AVersionSixFileGainsThePrincipalColumnFilledFromTheBodies) {
  TempDir dir;
  const std::string path = dir.File("v6.db");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok());
    for (int i = 1; i <= 4; ++i) {
      DecisionRecord r = Record("e" + std::to_string(i), "w1", i);
      r.ns = "site";
      r.principal = i % 2 == 0 ? "gateway-b" : "gateway-a";
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
  }
  // As version 6 wrote it: the principal in the bodies only.
  ExecSql(path,
          "DROP INDEX decisions_by_principal; ALTER TABLE decisions DROP COLUMN principal; "
          "UPDATE schema_version SET version = 6;");
  {
    auto store = LtmStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    DecisionRecord r = Record("e5", "w1", 5);
    r.ns = "site";
    r.principal = "gateway-b";
    ASSERT_TRUE((*store)->AddDecision(r).ok());
    EXPECT_EQ(r.seq, 5);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::vector<std::string> principals;
  sqlite3_exec(
      db, "SELECT principal FROM decisions ORDER BY seq",
      [](void* out, int, char** values, char**) {
        static_cast<std::vector<std::string>*>(out)->push_back(values[0]);
        return 0;
      },
      &principals, nullptr);
  std::string plan;
  sqlite3_exec(
      db,
      "EXPLAIN QUERY PLAN SELECT seq FROM decisions INDEXED BY decisions_by_principal WHERE namespace = "
      "'site' "
      "AND principal = 'gateway-b' AND seq > 0 ORDER BY seq",
      [](void* out, int n, char** values, char**) {
        *static_cast<std::string*>(out) += values[n - 1];
        return 0;
      },
      &plan, nullptr);
  sqlite3_close(db);
  EXPECT_EQ(principals,
            (std::vector<std::string>{"gateway-a", "gateway-b", "gateway-a", "gateway-b", "gateway-b"}));
  EXPECT_NE(plan.find("decisions_by_principal"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << "the index gives seq order: " << plan;

  auto log = OpenSqliteDecisionLog(path);
  ASSERT_TRUE(log.ok());
  DecisionQuery own;
  own.ns = "site";
  own.principal = "gateway-b";
  auto page = (*log)->List(own);
  ASSERT_TRUE(page.ok()) << page.status().ToString();
  ASSERT_EQ(page->records.size(), 3u);
  EXPECT_EQ(page->records[0].event_id, "e2");
  EXPECT_EQ(page->records[2].event_id, "e5");
  EXPECT_FALSE(VerifyFile(path).first_break.has_value());

  // The column is checked against the body like the others.
  ExecSql(path, "UPDATE decisions SET principal = 'gateway-a' WHERE seq = 4");
  const ChainReport report = VerifyFile(path);
  ASSERT_TRUE(report.first_break.has_value());
  EXPECT_EQ(report.first_break->seq, 4);
  EXPECT_NE(report.first_break->reason.find("principal column"), std::string::npos);
}

TEST(DecisionLogOpen, RefusesMissingFilesAndFilesWithoutRecords) {
  TempDir dir;
  EXPECT_EQ(OpenSqliteDecisionLog(dir.File("missing.db")).status().code(), StatusCode::kNotFound);
  ExecSql(dir.File("plain.db"), "CREATE TABLE t(x)");
  EXPECT_EQ(OpenSqliteDecisionLog(dir.File("plain.db")).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace locomem::memory
