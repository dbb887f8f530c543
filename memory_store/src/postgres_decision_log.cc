// DecisionLog over a PostgreSQL LTM database (OpenPostgresDecisionLog,
// decision_log.h): reads ltm_decisions and the tables beside it on a
// connection of its own, beside the stores writing it.
#include <chrono>
#include <utility>

#include "decision_chain.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/postgres_records.h"
#include "postgres_conn.h"
#include "postgres_rows.h"

namespace locomem::memory {
namespace {

using pg::Param;

// Rows read per statement while verifying (keyset pagination on seq), so a
// chain of millions is walked in bounded memory.
constexpr int kVerifyPage = 4096;

constexpr const char* kColumns =
    "namespace, seq, event_id, session_id, principal, capture_time, final_mode, needs_confirmation, body, "
    "prev_sha256, record_sha256";

StoredDecision RowOf(const pg::Rows& r, int i) {
  StoredDecision row;
  row.ns = r.Bytes(i, 0);
  row.seq = r.Int(i, 1);
  row.event_id = r.Bytes(i, 2);
  row.session_id = r.Bytes(i, 3);
  row.principal = r.Bytes(i, 4);
  row.capture_time = r.Double(i, 5);
  row.final_mode = r.Int(i, 6);
  row.needs_confirmation = r.Bytes(i, 7) == std::string(1, '\1');
  row.body = r.Bytes(i, 8);
  row.prev_sha256 = r.Bytes(i, 9);
  row.record_sha256 = r.Bytes(i, 10);
  return row;
}

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

class PostgresDecisionLog final : public DecisionLog {
 public:
  explicit PostgresDecisionLog(std::unique_ptr<pg::Connection> conn) : conn_(std::move(conn)) {}

  Result<DecisionRecord> Get(const std::string& ns, const std::string& event_id) override {
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->ExecPrepared("get_decision",
                                                         std::string("SELECT ") + kColumns +
                                                             " FROM ltm_decisions WHERE namespace = $1 "
                                                             "AND event_id = $2 ORDER BY seq DESC LIMIT 1",
                                                         {Param::Text(ns), Param::Text(event_id)}));
    if (r.size() == 0)
      return NotFound("no decision record of event '" + event_id + "' in namespace '" + ns + "'");
    return RecordOfRow(RowOf(r, 0));
  }

  Result<DecisionPage> List(const DecisionQuery& q) override {
    // The rows are bounded by an index before they are ordered by seq: with a
    // session, its records in the capture window (a MATERIALIZED CTE, so the
    // planner cannot trade the session index for a walk of the whole
    // namespace in seq order); a gateway's own records through
    // (namespace, principal, seq); otherwise the namespace in seq order.
    std::vector<Param> params{Param::Text(q.ns), Param::Int(q.after_seq)};
    auto next = [&](Param p) {
      params.push_back(std::move(p));
      return "$" + std::to_string(params.size());
    };
    std::string where = "namespace = $1 AND seq > $2";
    if (q.session_id) where += " AND session_id = " + next(Param::Text(*q.session_id));
    if (q.from) where += " AND capture_time >= " + next(Param::Double(*q.from));
    if (q.to) where += " AND capture_time < " + next(Param::Double(*q.to));
    if (q.mode) where += " AND final_mode = " + next(Param::Int(static_cast<std::int64_t>(*q.mode)));
    if (q.needs_confirmation)
      where += " AND needs_confirmation = " + next(Param::Text(*q.needs_confirmation ? "true" : "false"));
    if (q.principal) where += " AND principal = " + next(Param::Text(*q.principal));
    const int limit = q.limit > 0 ? q.limit : 100;
    // One more than asked: whether a next page exists.
    const std::string limit_param = next(Param::Int(static_cast<std::int64_t>(limit) + 1));
    const std::string sql = q.session_id ? std::string("WITH window_rows AS MATERIALIZED (SELECT ") +
                                               kColumns + " FROM ltm_decisions WHERE " + where +
                                               ") SELECT * FROM window_rows ORDER BY seq LIMIT " + limit_param
                                         : std::string("SELECT ") + kColumns + " FROM ltm_decisions WHERE " +
                                               where + " ORDER BY seq LIMIT " + limit_param;
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(sql, params));
    DecisionPage page;
    for (int i = 0; i < r.size(); ++i) {
      if (static_cast<int>(page.records.size()) == limit) {
        page.next_seq = page.records.back().seq;
        break;
      }
      LOCOMEM_ASSIGN_OR_RETURN(DecisionRecord rec, RecordOfRow(RowOf(r, i)));
      page.records.push_back(std::move(rec));
    }
    return page;
  }

  Result<std::vector<std::string>> Namespaces() override {
    // Distinct namespaces by skipping along the primary key (a loose index
    // scan), not by reading every record.
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(R"sql(WITH RECURSIVE names AS (
  (SELECT namespace FROM ltm_decisions ORDER BY namespace LIMIT 1)
  UNION ALL
  SELECT (SELECT d.namespace FROM ltm_decisions d WHERE d.namespace > names.namespace
          ORDER BY d.namespace LIMIT 1) FROM names WHERE names.namespace IS NOT NULL)
SELECT namespace FROM names WHERE namespace IS NOT NULL ORDER BY namespace)sql"));
    std::vector<std::string> out;
    for (int i = 0; i < r.size(); ++i) out.push_back(r.Bytes(i, 0));
    return out;
  }

  Result<ChainReport> Verify(const std::string& ns) override {
    std::vector<std::string> names;
    if (ns.empty()) {
      LOCOMEM_ASSIGN_OR_RETURN(names, Namespaces());
    } else {
      names.push_back(ns);
    }
    ChainReport report;
    for (const auto& name : names) {
      ++report.namespaces;
      ChainWalker walk(name);
      std::int64_t after = 0;
      bool more = true;
      while (more && !report.first_break) {
        LOCOMEM_ASSIGN_OR_RETURN(
            auto r, conn_->ExecPrepared("verify_decisions",
                                        std::string("SELECT ") + kColumns +
                                            " FROM ltm_decisions WHERE namespace = $1 "
                                            "AND seq > $2 ORDER BY seq LIMIT $3",
                                        {Param::Text(name), Param::Int(after), Param::Int(kVerifyPage)}));
        for (int i = 0; i < r.size() && !report.first_break; ++i) {
          StoredDecision row = RowOf(r, i);
          after = row.seq;
          report.first_break = walk.Next(row);
        }
        more = r.size() == kVerifyPage;
      }
      report.records += walk.records();
      if (report.first_break) break;
      if (auto head = walk.head()) report.heads.push_back(*head);
    }
    return report;
  }

  Result<DecisionInputs> Inputs(const std::string& ns, const std::string& event_id) override {
    // The newest record of the event, as Get answers.
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->ExecPrepared("decision_inputs",
                                                         "SELECT i.grid, i.audio, i.context FROM "
                                                         "ltm_decisions d JOIN ltm_decision_inputs i "
                                                         "ON i.namespace = d.namespace AND i.seq = d.seq "
                                                         "WHERE d.namespace = $1 AND d.event_id = $2 "
                                                         "ORDER BY d.seq DESC LIMIT 1",
                                                         {Param::Text(ns), Param::Text(event_id)}));
    if (r.size() == 0)
      return NotFound("no inputs kept for event '" + event_id + "' in namespace '" + ns +
                      "' (decisions.keep_inputs, or pruned)");
    DecisionInputs in;
    in.grid = r.Bytes(0, 0);
    in.audio = r.Bytes(0, 1);
    in.context = r.Bytes(0, 2);
    return in;
  }

  Result<StoredModel> Model(const std::string& ns, const std::string& model_id) override {
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec(std::string("SELECT ") + kModelColumns +
                                                     " FROM ltm_models WHERE namespace = $1 AND id = $2",
                                                 {Param::Text(ns), Param::Text(model_id)}));
    if (r.size() == 0) return NotFound("no model '" + model_id + "' is stored for namespace '" + ns + "'");
    return ReadModel(r, 0);
  }

  Status PutConfig(const std::string& sha256, const std::string& text) override {
    return conn_
        ->Exec(
            "INSERT INTO ltm_decision_configs(sha256, body, first_used) VALUES ($1, $2, $3) "
            "ON CONFLICT (sha256) DO NOTHING",
            {Param::Text(sha256), Param::Bytes(text), Param::Double(WallSeconds())})
        .status();
  }

  Result<std::string> Config(const std::string& sha256) override {
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec("SELECT body FROM ltm_decision_configs WHERE sha256 = $1",
                                                 {Param::Text(sha256)}));
    if (r.size() == 0) return NotFound("no configuration with SHA-256 " + sha256 + " is stored");
    return r.Bytes(0, 0);
  }

  Result<InputsPruned> PruneInputs(const InputRetention& retention, double now) override {
    InputsPruned out;
    LOCOMEM_RETURN_IF_ERROR(conn_->Begin());
    auto fail = [&](const Status& s) {
      conn_->Rollback();
      return s;
    };
    if (retention.retention_days > 0) {
      auto aged = conn_->Exec(
          "WITH gone AS (DELETE FROM ltm_decision_inputs WHERE stored_at < $1 RETURNING bytes) "
          "SELECT count(*)::bigint, coalesce(sum(bytes), 0)::bigint FROM gone",
          {Param::Double(now - retention.retention_days * 86400.0)});
      if (!aged.ok()) return fail(aged.status());
      out.by_age = aged->Int(0, 0);
      out.bytes += aged->Int(0, 1);
    }
    auto left =
        conn_->Exec("SELECT count(*)::bigint, coalesce(sum(bytes), 0)::bigint FROM ltm_decision_inputs");
    if (!left.ok()) return fail(left.status());
    out.kept = left->Int(0, 0);
    out.kept_bytes = left->Int(0, 1);
    if (retention.max_bytes > 0 && out.kept_bytes > retention.max_bytes) {
      // Oldest first until the rest fits: a row goes when the bytes stored
      // before it are still short of the excess.
      auto sized = conn_->Exec(
          "WITH ranked AS (SELECT namespace, seq, bytes, sum(bytes) OVER (ORDER BY stored_at, seq, "
          "namespace) "
          "- bytes AS before FROM ltm_decision_inputs), "
          "gone AS (DELETE FROM ltm_decision_inputs i USING ranked r WHERE i.namespace = r.namespace AND "
          "i.seq = r.seq AND r.before < $1 RETURNING i.bytes) "
          "SELECT count(*)::bigint, coalesce(sum(bytes), 0)::bigint FROM gone",
          {Param::Int(out.kept_bytes - retention.max_bytes)});
      if (!sized.ok()) return fail(sized.status());
      out.by_size = sized->Int(0, 0);
      out.bytes += sized->Int(0, 1);
      out.kept -= out.by_size;
      out.kept_bytes -= sized->Int(0, 1);
    }
    LOCOMEM_RETURN_IF_ERROR(conn_->Commit());
    return out;
  }

  Status AddFeedback(DecisionFeedback& f) override {
    // One statement: the event's newest record is read and named in one go.
    LOCOMEM_ASSIGN_OR_RETURN(
        auto r, conn_->Exec("INSERT INTO ltm_decision_feedback(namespace, event_id, decision_seq, "
                            "decision_sha256, confirmed_mode, principal, at) "
                            "SELECT namespace, event_id, seq, record_sha256, $3, $4, $5 FROM ltm_decisions "
                            "WHERE namespace = $1 AND event_id = $2 ORDER BY seq DESC LIMIT 1 "
                            "RETURNING decision_seq, decision_sha256",
                            {Param::Text(f.ns), Param::Text(f.event_id),
                             Param::Int(static_cast<std::int64_t>(f.confirmed_mode)),
                             Param::Text(f.principal), Param::Double(f.at)}));
    if (r.size() == 0)
      return NotFound("no decision record of event '" + f.event_id + "' in namespace '" + f.ns + "'");
    f.decision_seq = r.Int(0, 0);
    f.decision_sha256 = r.Bytes(0, 1);
    return Status::Ok();
  }

  Result<std::vector<DecisionFeedback>> FeedbackOf(const std::string& ns,
                                                   const std::string& event_id) override {
    LOCOMEM_ASSIGN_OR_RETURN(auto r, conn_->Exec("SELECT decision_seq, decision_sha256, confirmed_mode, "
                                                 "principal, at FROM ltm_decision_feedback WHERE namespace = "
                                                 "$1 AND event_id = $2 ORDER BY at, id",
                                                 {Param::Text(ns), Param::Text(event_id)}));
    std::vector<DecisionFeedback> out;
    for (int i = 0; i < r.size(); ++i) {
      DecisionFeedback f;
      f.ns = ns;
      f.event_id = event_id;
      f.decision_seq = r.Int(i, 0);
      f.decision_sha256 = r.Bytes(i, 1);
      const auto mode = r.Int(i, 2);
      f.confirmed_mode = mode >= 1 && mode <= kModeCount ? static_cast<Mode>(mode) : Mode::kLevelGround;
      f.principal = r.Bytes(i, 3);
      f.at = r.Double(i, 4);
      out.push_back(std::move(f));
    }
    return out;
  }

 private:
  std::unique_ptr<pg::Connection> conn_;
};

}  // namespace

Result<std::unique_ptr<DecisionLog>> OpenPostgresDecisionLog(const PostgresOptions& options) {
  if (options.dsn.empty()) return InvalidArgument("no PostgreSQL DSN (--postgres or LOCOMEM_PG_DSN)");
  const std::string name = "postgres:" + RedactDsn(options.dsn);
  auto conn = pg::Connection::Open(options.dsn, options.connect_timeout_seconds);
  if (!conn.ok()) return conn.status().WithContext("LTM database '" + name + "'");
  // A reader migrates nothing: the stores writing the database do.
  LOCOMEM_ASSIGN_OR_RETURN(auto has, (*conn)->Exec("SELECT to_regclass('ltm_decisions') IS NOT NULL"));
  if (has.Bytes(0, 0) != std::string(1, '\1')) {
    return FailedPrecondition(
        "'" + name +
        "' holds no decision records (not a locomem LTM database, or one older than "
        "migration 4; opening it with locomem-memory or locomem-prediction migrates it)");
  }
  return std::unique_ptr<DecisionLog>(new PostgresDecisionLog(std::move(*conn)));
}

}  // namespace locomem::memory
