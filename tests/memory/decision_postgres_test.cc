// Decision records in a real PostgreSQL 15 (support/postgres_server.h): the
// record written in its event's transaction (both or neither), the chain
// extended by concurrent writers of one namespace without forking, every
// tampering `verify` must name (the tables edited with SQL), the reads the
// service and the CLI use, and the real `locomem decisions --postgres`.
#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <atomic>
#include <thread>
#include <vector>

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"
#include "support/postgres_server.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using locomem::testing::PostgresServer;
using locomem::testing::PostgresTest;
using testing::Axis;
using testing::MakeEvent;
using testing::TempDir;

DecisionRecord Record(const std::string& event_id, const std::string& session, double t,
                      const std::string& principal = "gateway-a", Mode mode = Mode::kLevelGround) {
  DecisionRecord r;
  r.event_id = event_id;
  r.session_id = session;
  r.principal = principal;
  r.capture_time = t;
  r.received_at = 1.7e9 + t;
  r.answered_at = 1.7e9 + t + 0.004;
  r.command = "I'm walking forward";
  r.grid_sha256 = std::string(64, 'a');
  SourceDistribution fused;
  fused.p.fill(0.05);
  fused.p[static_cast<std::size_t>(ModeIndex(mode))] = 0.45;
  r.evidence.push_back(fused);
  r.guard = GuardAction::kAllowed;
  r.original_mode = mode;
  r.final_mode = mode;
  r.final_probability = 0.45;
  r.backend = "local";
  r.model_id = "local";
  r.calibration_model_id = "fusion-cold";
  return r;
}

class DecisionPostgresTest : public PostgresTest {
 protected:
  static Result<std::unique_ptr<LtmStore>> OpenStore(const std::string& dsn) {
    LtmConfig c;
    c.store = StoreKind::kPostgres;
    c.postgres.dsn = dsn;
    return LtmStore::Open("", c);
  }
  static std::unique_ptr<DecisionLog> OpenLog(const std::string& dsn) {
    PostgresOptions o;
    o.dsn = dsn;
    auto log = OpenPostgresDecisionLog(o);
    EXPECT_TRUE(log.ok()) << log.status().ToString();
    return log.ok() ? std::move(*log) : nullptr;
  }
  static std::string Scalar(const std::string& dsn, const std::string& sql) {
    PGconn* conn = PQconnectdb(dsn.c_str());
    PGresult* res = PQexec(conn, sql.c_str());
    std::string out = PQntuples(res) > 0 ? PQgetvalue(res, 0, 0) : "";
    PQclear(res);
    PQfinish(conn);
    return out;
  }
  void Sql(const std::string& dsn, const std::string& sql) {
    std::string error;
    ASSERT_TRUE(PostgresServer::Execute(dsn, sql, &error)) << sql << ": " << error;
  }
  /// Five chained records of namespace "site" (events e1..e5, session w1), each with its event.
  void WriteFive(const std::string& dsn) {
    auto store = OpenStore(dsn);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    for (int i = 1; i <= 5; ++i) {
      LtmEvent e = MakeEvent("site", Axis(4, i % 4), Axis(4, i % 4), Mode::kLevelGround, i);
      e.id = "e" + std::to_string(i);
      e.session_id = "w1";
      DecisionRecord r = Record(e.id, "w1", i);
      ASSERT_TRUE((*store)->AddWithDecision(e, r).ok());
      EXPECT_EQ(r.seq, i);
    }
    ASSERT_TRUE((*store)->Close().ok());
  }
  static std::optional<ChainBreak> BreakOf(const std::string& dsn) {
    auto log = OpenLog(dsn);
    auto report = log->Verify("");
    EXPECT_TRUE(report.ok()) << report.status().ToString();
    return report->first_break;
  }
};

TEST_F(DecisionPostgresTest, RecordIsWrittenWithItsEventOrNotAtAll) {
  const std::string dsn = FreshDatabase();
  auto store = OpenStore(dsn);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 1.0);
  e.id = "e1";
  DecisionRecord r1 = Record("e1", "w1", 1.0);
  ASSERT_TRUE((*store)->AddWithDecision(e, r1).ok());
  EXPECT_EQ(r1.seq, 1);
  EXPECT_EQ(r1.prev_sha256, kGenesisSha256);
  // A NoMem record alone chains on.
  DecisionRecord r2 = Record("e2", "w1", 2.0);
  r2.ns = "site";
  ASSERT_TRUE((*store)->AddDecision(r2).ok());
  EXPECT_EQ(r2.seq, 2);
  EXPECT_EQ(r2.prev_sha256, r1.record_sha256);

  // The store refuses the event (a duplicate id): no record either.
  DecisionRecord dup = Record("e1", "w1", 3.0);
  EXPECT_FALSE((*store)->AddWithDecision(e, dup).ok());
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_decisions"), "2");

  // The record's insert fails (a trigger refuses it): the event is not stored either.
  Sql(dsn,
      "CREATE FUNCTION refuse_doomed() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN RAISE EXCEPTION "
      "'refused'; END $$");
  Sql(dsn,
      "CREATE TRIGGER refuse_doomed BEFORE INSERT ON ltm_decisions FOR EACH ROW WHEN (NEW.event_id = "
      "'doomed') EXECUTE FUNCTION refuse_doomed()");
  LtmEvent doomed = MakeEvent("site", Axis(4, 1), Axis(4, 1), Mode::kLevelGround, 4.0);
  doomed.id = "doomed";
  DecisionRecord rd = Record("doomed", "w1", 4.0);
  EXPECT_FALSE((*store)->AddWithDecision(doomed, rd).ok());
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_events WHERE id = 'doomed'"), "0");
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_decisions WHERE event_id = 'doomed'"), "0");
  // The chain goes on from the last stored record.
  LtmEvent e3 = MakeEvent("site", Axis(4, 2), Axis(4, 2), Mode::kLevelGround, 5.0);
  e3.id = "e3";
  DecisionRecord r3 = Record("e3", "w1", 5.0);
  ASSERT_TRUE((*store)->AddWithDecision(e3, r3).ok());
  EXPECT_EQ(r3.seq, 3);
  EXPECT_EQ(r3.prev_sha256, r2.record_sha256);
  EXPECT_EQ(Scalar(dsn, "SELECT count(*) FROM ltm_events WHERE id IN ('e1', 'e3')"), "2");

  auto log = OpenLog(dsn);
  auto got = log->Get("site", "e3");
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->record_sha256, r3.record_sha256);
  EXPECT_EQ(ChainSha256(got->prev_sha256, got->stored_body), got->record_sha256);
  EXPECT_EQ(log->Get("site", "doomed").status().code(), StatusCode::kNotFound);
  auto report = log->Verify("");
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->first_break);
  EXPECT_EQ(report->records, 3);
  ASSERT_EQ(report->heads.size(), 1u);
  EXPECT_EQ(report->heads[0].record_sha256, r3.record_sha256);
}

TEST_F(DecisionPostgresTest, VerifyNamesAnEditedRecord) {
  const std::string dsn = FreshDatabase();
  WriteFive(dsn);
  EXPECT_FALSE(BreakOf(dsn));
  Sql(dsn,
      "UPDATE ltm_decisions SET body = convert_to(replace(convert_from(body, 'UTF8'), 'walking', "
      "'running'), 'UTF8') WHERE seq = 3");
  auto b = BreakOf(dsn);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->seq, 3);
  EXPECT_EQ(b->event_id, "e3");
  EXPECT_NE(b->reason.find("edited"), std::string::npos) << b->reason;
}

TEST_F(DecisionPostgresTest, VerifyNamesAnEditedColumnAndPrincipal) {
  const std::string dsn = FreshDatabase();
  WriteFive(dsn);
  Sql(dsn, "UPDATE ltm_decisions SET principal = 'gateway-b' WHERE seq = 2");
  auto b = BreakOf(dsn);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->seq, 2);
  EXPECT_NE(b->reason.find("principal column"), std::string::npos) << b->reason;
}

TEST_F(DecisionPostgresTest, VerifyNamesADeletedRecord) {
  const std::string dsn = FreshDatabase();
  WriteFive(dsn);
  Sql(dsn, "DELETE FROM ltm_decisions WHERE seq = 3");
  auto b = BreakOf(dsn);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->seq, 4);
  EXPECT_NE(b->reason.find("expected seq 3"), std::string::npos) << b->reason;
}

TEST_F(DecisionPostgresTest, VerifyNamesReorderedRecords) {
  const std::string dsn = FreshDatabase();
  WriteFive(dsn);
  // Two records swap their places: their seq columns no longer match their bodies.
  Sql(dsn, "UPDATE ltm_decisions SET seq = -2 WHERE seq = 2");
  Sql(dsn, "UPDATE ltm_decisions SET seq = 2 WHERE seq = 4");
  Sql(dsn, "UPDATE ltm_decisions SET seq = 4 WHERE seq = -2");
  auto b = BreakOf(dsn);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->seq, 2);
  EXPECT_NE(b->reason.find("moved"), std::string::npos) << b->reason;

  // Rewritten consistently (columns and bodies swapped, the hashes kept): the links break.
  const std::string dsn2 = FreshDatabase();
  WriteFive(dsn2);
  Sql(dsn2,
      "UPDATE ltm_decisions d SET body = o.body, prev_sha256 = o.prev_sha256, record_sha256 = "
      "o.record_sha256, "
      "event_id = o.event_id, capture_time = o.capture_time FROM ltm_decisions o WHERE d.namespace = "
      "o.namespace AND ((d.seq = 2 AND o.seq = 3) OR (d.seq = 3 AND o.seq = 2))");
  auto b2 = BreakOf(dsn2);
  ASSERT_TRUE(b2);
  EXPECT_EQ(b2->seq, 2);
}

TEST_F(DecisionPostgresTest, ConcurrentWritersOfOneNamespaceKeepOneChain) {
  const std::string dsn = FreshDatabase();
  constexpr int kStores = 3;
  constexpr int kPerThread = 40;
  std::vector<std::unique_ptr<LtmStore>> stores;
  for (int s = 0; s < kStores; ++s) {
    auto store = OpenStore(dsn);  // one connection each: writers in separate sessions
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    stores.push_back(std::move(*store));
  }
  std::atomic<int> failures{0};
  std::vector<std::thread> writers;
  for (int s = 0; s < kStores; ++s) {
    for (int t = 0; t < 2; ++t) {
      writers.emplace_back([&, s, t] {
        for (int i = 0; i < kPerThread; ++i) {
          const std::string id = "s" + std::to_string(s) + "-t" + std::to_string(t) + "-" + std::to_string(i);
          DecisionRecord r = Record(id, "w" + std::to_string(s), i);
          Status st;
          if (i % 2 == 0) {
            LtmEvent e = MakeEvent("site", Axis(4, i % 4), Axis(4, i % 4), Mode::kLevelGround, i);
            e.id = id;
            st = stores[s]->AddWithDecision(e, r).status();
          } else {
            r.ns = "site";
            st = stores[s]->AddDecision(r);
          }
          if (!st.ok()) ++failures;
        }
      });
    }
  }
  for (auto& w : writers) w.join();
  EXPECT_EQ(failures.load(), 0);
  auto log = OpenLog(dsn);
  auto report = log->Verify("site");
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_FALSE(report->first_break) << report->first_break->reason;
  EXPECT_EQ(report->records, kStores * 2 * kPerThread);
  EXPECT_EQ(Scalar(dsn, "SELECT count(DISTINCT prev_sha256) FROM ltm_decisions"),
            std::to_string(kStores * 2 * kPerThread));
}

TEST_F(DecisionPostgresTest, ListsBySessionTimeAndPrincipalInPages) {
  const std::string dsn = FreshDatabase();
  {
    auto store = OpenStore(dsn);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    for (int i = 1; i <= 12; ++i) {
      DecisionRecord r =
          Record("e" + std::to_string(i), i % 2 == 0 ? "w2" : "w1", i, i % 3 == 0 ? "gateway-b" : "gateway-a",
                 i == 5 ? Mode::kStairDescension : Mode::kLevelGround);
      r.ns = "site";
      r.needs_confirmation = i == 7;
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
  }
  auto log = OpenLog(dsn);
  DecisionQuery q;
  q.ns = "site";
  q.session_id = "w1";
  q.from = 3;
  q.to = 10;  // w1 in [3, 10): e3, e5, e7, e9
  q.limit = 3;
  auto page = log->List(q);
  ASSERT_TRUE(page.ok()) << page.status().ToString();
  ASSERT_EQ(page->records.size(), 3u);
  EXPECT_EQ(page->records[0].event_id, "e3");
  EXPECT_EQ(page->records[2].event_id, "e7");
  ASSERT_GT(page->next_seq, 0);
  q.after_seq = page->next_seq;
  auto rest = log->List(q);
  ASSERT_TRUE(rest.ok());
  ASSERT_EQ(rest->records.size(), 1u);
  EXPECT_EQ(rest->records[0].event_id, "e9");
  EXPECT_EQ(rest->next_seq, 0);

  DecisionQuery own;  // a gateway without a session: its own records only
  own.ns = "site";
  own.principal = "gateway-b";
  auto mine = log->List(own);
  ASSERT_TRUE(mine.ok());
  ASSERT_EQ(mine->records.size(), 4u);  // e3, e6, e9, e12
  for (const auto& r : mine->records) EXPECT_EQ(r.principal, "gateway-b");

  DecisionQuery flagged;
  flagged.ns = "site";
  flagged.needs_confirmation = true;
  auto f = log->List(flagged);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->records.size(), 1u);
  EXPECT_EQ(f->records[0].event_id, "e7");
  DecisionQuery by_mode;
  by_mode.ns = "site";
  by_mode.mode = Mode::kStairDescension;
  auto m = log->List(by_mode);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->records.size(), 1u);
  EXPECT_EQ(m->records[0].event_id, "e5");
  auto names = log->Namespaces();
  ASSERT_TRUE(names.ok());
  EXPECT_EQ(*names, std::vector<std::string>{"site"});
}

TEST_F(DecisionPostgresTest, KeepsInputsFeedbackAndConfigurations) {
  const std::string dsn = FreshDatabase();
  {
    auto store = OpenStore(dsn);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    LtmEvent e = MakeEvent("site", Axis(4, 0), Axis(4, 0), Mode::kLevelGround, 1.0);
    e.id = "e1";
    DecisionRecord r = Record("e1", "w1", 1.0);
    auto in = std::make_shared<DecisionInputs>();
    in->grid = std::string("\xff\xd8\x00grid", 7);  // bytes with a NUL survive
    in->audio = "RIFF";
    in->context = "{}";
    r.inputs = in;
    ASSERT_TRUE((*store)->AddWithDecision(e, r).ok());
  }
  auto log = OpenLog(dsn);
  auto kept = log->Inputs("site", "e1");
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->grid, std::string("\xff\xd8\x00grid", 7));
  EXPECT_EQ(kept->audio, "RIFF");

  DecisionFeedback fb;
  fb.ns = "site";
  fb.event_id = "e1";
  fb.confirmed_mode = Mode::kStairDescension;
  fb.principal = "gateway-a";
  fb.at = 1.8e9;
  ASSERT_TRUE(log->AddFeedback(fb).ok());
  EXPECT_EQ(fb.decision_seq, 1);
  auto record = log->Get("site", "e1");
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(fb.decision_sha256, record->record_sha256);
  auto all = log->FeedbackOf("site", "e1");
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].confirmed_mode, Mode::kStairDescension);
  DecisionFeedback none = fb;
  none.event_id = "nope";
  EXPECT_EQ(log->AddFeedback(none).code(), StatusCode::kNotFound);

  ASSERT_TRUE(log->PutConfig("abc", "agent: {}\n").ok());
  ASSERT_TRUE(log->PutConfig("abc", "other").ok());  // the first is kept
  auto config = log->Config("abc");
  ASSERT_TRUE(config.ok());
  EXPECT_EQ(*config, "agent: {}\n");

  InputRetention keep_nothing;
  keep_nothing.retention_days = 0;
  keep_nothing.max_bytes = 1;
  auto pruned = log->PruneInputs(keep_nothing, 1.8e9);
  ASSERT_TRUE(pruned.ok()) << pruned.status().ToString();
  EXPECT_EQ(pruned->by_size, 1);
  EXPECT_EQ(pruned->kept, 0);
  EXPECT_EQ(log->Inputs("site", "e1").status().code(), StatusCode::kNotFound);
  auto report = log->Verify("");  // the record stays, and verifies
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->first_break);
}

TEST_F(DecisionPostgresTest, TheCliListsShowsAndVerifiesThePostgresRecords) {
  const std::string dsn = FreshDatabase();
  WriteFive(dsn);
  TempDir dir;
  auto run = [&](std::vector<std::string> args, const std::string& name) {
    std::vector<std::string> argv{"decisions", "--postgres", dsn, "--namespace", "site"};
    argv.insert(argv.end(), args.begin(), args.end());
    return locomem::testing::RunToExit(locomem::testing::ChildProcess::Options::Command(
                                           locomem::testing::BinaryPath("clients/cli/locomem"), argv),
                                       dir.File(name), std::chrono::seconds(60));
  };
  auto verified = run({"verify"}, "verify");
  EXPECT_EQ(verified.code, 0) << verified.err;
  EXPECT_NE(verified.out.find("OK: 5 records in 1 namespaces"), std::string::npos) << verified.out;
  auto listed = run({"list", "--session", "w1", "--from", "2", "--to", "4"}, "list");
  EXPECT_EQ(listed.code, 0) << listed.err;
  EXPECT_NE(listed.out.find("e2"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("e3"), std::string::npos) << listed.out;
  EXPECT_EQ(listed.out.find("e4"), std::string::npos) << listed.out;
  auto shown = run({"show", "e4"}, "show");
  EXPECT_EQ(shown.code, 0) << shown.err;
  EXPECT_NE(shown.out.find("e4"), std::string::npos);
  auto exported = run({"export", "--format", "jsonl"}, "export");
  EXPECT_EQ(exported.code, 0) << exported.err;
  EXPECT_EQ(std::count(exported.out.begin(), exported.out.end(), '\n'), 5);

  Sql(dsn, "DELETE FROM ltm_decisions WHERE seq = 2");
  auto broken = run({"verify"}, "broken");
  EXPECT_EQ(broken.code, 3) << broken.out << broken.err;
  EXPECT_NE(broken.out.find("BROKEN: namespace site, record seq 3"), std::string::npos) << broken.out;
  auto both = locomem::testing::RunToExit(
      locomem::testing::ChildProcess::Options::Command(
          locomem::testing::BinaryPath("clients/cli/locomem"),
          {"decisions", "--postgres", "host=127.0.0.1 port=1 dbname=none connect_timeout=2", "verify"}),
      dir.File("unreachable"), std::chrono::seconds(60));
  EXPECT_EQ(both.code, 1);
  EXPECT_NE(both.err.find("UNAVAILABLE"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace locomem::memory
