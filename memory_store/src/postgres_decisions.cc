#include "postgres_decisions.h"

#include <chrono>

#include "locomem/memory/decision_log.h"

namespace locomem::memory {
namespace {

using pg::Param;

// Class half of the per-namespace chain lock ("dc" in ASCII); the other half
// is hashtext(namespace). Two namespaces of one hash share a lock: they take
// turns, which costs a wait, never a fork.
constexpr std::int64_t kDecisionChainLockClass = 0x6463;

}  // namespace

// body is bytea, not text: the chain hashes the body's bytes, and bytea keeps
// them exactly whatever the database's and the client's encodings. The other
// columns copy what queries filter on (Verify checks they agree with the
// body): (namespace, session_id, capture_time) serves a session's list,
// (namespace, principal, seq) a gateway's own records in commit order,
// (namespace, event_id, seq) one event's newest record.
const std::vector<const char*>& PostgresDecisionTables() {
  static const std::vector<const char*> statements{
      R"sql(CREATE TABLE ltm_decisions (
  namespace text NOT NULL,
  seq bigint NOT NULL,                     -- 1, 2, ... per namespace: the chain's order
  event_id text NOT NULL,
  session_id text NOT NULL,
  principal text NOT NULL,                 -- the token's name; '' with access control off
  capture_time double precision NOT NULL,
  final_mode integer NOT NULL,
  needs_confirmation boolean NOT NULL,
  body bytea NOT NULL,                     -- the canonical JSON body, hashed as stored
  prev_sha256 text NOT NULL,
  record_sha256 text NOT NULL,
  PRIMARY KEY (namespace, seq)
))sql",
      "CREATE INDEX ltm_decisions_by_session ON ltm_decisions(namespace, session_id, capture_time)",
      "CREATE INDEX ltm_decisions_by_event ON ltm_decisions(namespace, event_id, seq)",
      "CREATE INDEX ltm_decisions_by_principal ON ltm_decisions(namespace, principal, seq)",
      R"sql(CREATE TABLE ltm_decision_inputs (
  namespace text NOT NULL,
  seq bigint NOT NULL,
  event_id text NOT NULL,
  grid bytea NOT NULL,
  audio bytea NOT NULL,
  context bytea NOT NULL,                  -- the replay context
  bytes bigint NOT NULL,                   -- grid, audio and context together
  stored_at double precision NOT NULL,     -- wall-clock seconds: pruning order
  PRIMARY KEY (namespace, seq)
))sql",
      "CREATE INDEX ltm_decision_inputs_by_age ON ltm_decision_inputs(stored_at)",
      R"sql(CREATE TABLE ltm_decision_feedback (
  id bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  namespace text NOT NULL,
  event_id text NOT NULL,
  decision_seq bigint NOT NULL,
  decision_sha256 text NOT NULL,
  confirmed_mode integer NOT NULL,
  principal text NOT NULL,
  at double precision NOT NULL
))sql",
      "CREATE INDEX ltm_decision_feedback_by_event ON ltm_decision_feedback(namespace, event_id)",
      R"sql(CREATE TABLE ltm_decision_configs (
  sha256 text PRIMARY KEY,
  body bytea NOT NULL,
  first_used double precision NOT NULL
))sql",
  };
  return statements;
}

Status LockDecisionChains(pg::Connection& conn, const std::set<std::string>& namespaces) {
  for (const std::string& ns : namespaces) {
    LOCOMEM_RETURN_IF_ERROR(conn.ExecPrepared("lock_decision_chain",
                                              "SELECT pg_advisory_xact_lock($1::integer, hashtext($2))",
                                              {Param::Int(kDecisionChainLockClass), Param::Text(ns)})
                                .status());
  }
  return Status::Ok();
}

Status InsertPostgresDecision(pg::Connection& conn, DecisionRecord& r) {
  LOCOMEM_ASSIGN_OR_RETURN(auto head, conn.ExecPrepared("decision_head",
                                                        "SELECT seq, record_sha256 FROM ltm_decisions "
                                                        "WHERE namespace = $1 ORDER BY seq DESC LIMIT 1",
                                                        {Param::Text(r.ns)}));
  const bool has = head.size() == 1;
  r.seq = has ? head.Int(0, 0) + 1 : 1;
  r.prev_sha256 = has ? head.Bytes(0, 1) : std::string(kGenesisSha256);
  const std::string body = CanonicalDecisionBody(r);
  r.record_sha256 = ChainSha256(r.prev_sha256, body);
  LOCOMEM_RETURN_IF_ERROR(
      conn.ExecPrepared("insert_decision",
                        "INSERT INTO ltm_decisions(namespace, seq, event_id, session_id, principal, "
                        "capture_time, final_mode, needs_confirmation, body, prev_sha256, record_sha256) "
                        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11)",
                        {Param::Text(r.ns), Param::Int(r.seq), Param::Text(r.event_id),
                         Param::Text(r.session_id), Param::Text(r.principal), Param::Double(r.capture_time),
                         Param::Int(static_cast<std::int64_t>(r.final_mode)),
                         Param::Text(r.needs_confirmation ? "true" : "false"), Param::Bytes(body),
                         Param::Text(r.prev_sha256), Param::Text(r.record_sha256)})
          .status());
  if (r.inputs == nullptr) return Status::Ok();
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return conn
      .ExecPrepared("insert_decision_inputs",
                    "INSERT INTO ltm_decision_inputs(namespace, seq, event_id, grid, audio, context, bytes, "
                    "stored_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
                    {Param::Text(r.ns), Param::Int(r.seq), Param::Text(r.event_id),
                     Param::Bytes(r.inputs->grid), Param::Bytes(r.inputs->audio),
                     Param::Bytes(r.inputs->context), Param::Int(r.inputs->bytes()), Param::Double(now)})
      .status();
}

}  // namespace locomem::memory
