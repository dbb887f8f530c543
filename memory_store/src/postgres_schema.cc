#include "postgres_schema.h"

#include <vector>

#include "locomem/memory/postgres_records.h"
#include "postgres_decisions.h"

namespace locomem::memory {
namespace {

// Key of the advisory lock held while migrating ("locomem" in ASCII).
constexpr std::int64_t kMigrationLock = 0x6c6f636f6d656d;

struct Migration {
  int version;
  const char* description;
  std::vector<const char*> statements;
};

// Every migration ever released, in order; never edited once released (add
// a new one instead).
const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> migrations{
      {1,
       "namespaces, events (float32 bytea embeddings and frame sets), fitted models",
       {R"sql(CREATE TABLE ltm_namespaces (
  name text PRIMARY KEY,
  text_dim integer NOT NULL,
  image_dim integer NOT NULL
))sql",
        R"sql(CREATE TABLE ltm_events (
  row_id bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- never reused: the vector-index label
  id text NOT NULL UNIQUE,
  namespace text NOT NULL REFERENCES ltm_namespaces(name),
  session_id text NOT NULL,
  mode integer NOT NULL,
  confirmed_mode integer,                -- NULL when not labelled
  category integer NOT NULL,             -- 1 routine, 2 safety_critical
  confidence double precision NOT NULL,
  vagueness double precision NOT NULL,
  discrepancy double precision NOT NULL,
  importance_score double precision NOT NULL,
  command text NOT NULL,
  summary text NOT NULL,
  captured_at double precision NOT NULL, -- the event's timestamp (capture time, seconds)
  base_importance double precision NOT NULL,
  last_reinforced double precision NOT NULL,
  importance double precision NOT NULL,
  access_count bigint NOT NULL,
  text_embedding bytea NOT NULL,
  image_embedding bytea NOT NULL,
  label_source integer NOT NULL,         -- LabelSource (0 prediction, 1 self-labelled, 2 guard override)
  frame_set bytea                        -- float32 per-frame descriptors, NULL when absent
))sql",
        "CREATE INDEX ltm_events_by_namespace ON ltm_events(namespace, row_id)",
        R"sql(CREATE TABLE ltm_models (
  namespace text NOT NULL,
  kind integer NOT NULL,                 -- ModelKind (1 fusion)
  version bigint NOT NULL,
  id text NOT NULL,
  body bytea NOT NULL,
  description text NOT NULL,
  created_at double precision NOT NULL,  -- wall-clock seconds
  PRIMARY KEY (namespace, kind, version)
))sql"}},
      {2,
       "change log of events in commit order, for stores following each other's writes",
       {R"sql(CREATE TABLE ltm_changes (
  seq bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- assigned under an advisory lock: commit order
  op smallint NOT NULL,                                 -- 1 insert or update, 2 delete
  row_id bigint NOT NULL,
  committed_at timestamptz NOT NULL DEFAULT now()
))sql"}},
      {3,
       "short-term memory shared by every replica (UNLOGGED), and the last maintenance run per namespace",
       {R"sql(CREATE UNLOGGED TABLE stm_sessions (
  session_id text PRIMARY KEY,
  appended bigint NOT NULL,                  -- entries ever appended: the session's per-session sequence
  newest_timestamp double precision NOT NULL, -- capture time of the newest entry; appends never go below it
  last_touched timestamptz NOT NULL          -- the database's clock, so every replica evicts alike
))sql",
        R"sql(CREATE UNLOGGED TABLE stm_entries (
  session_id text NOT NULL REFERENCES stm_sessions(session_id) ON DELETE CASCADE,
  seq bigint NOT NULL,                       -- stm_sessions.appended when it was appended
  captured_at double precision NOT NULL,
  event_id text NOT NULL,
  mode integer NOT NULL,
  command text NOT NULL,
  environment text NOT NULL,
  primary_object text NOT NULL,
  short_summary text NOT NULL,
  confidence double precision NOT NULL,
  vagueness double precision NOT NULL,
  discrepancy double precision NOT NULL,
  importance_score double precision NOT NULL,
  PRIMARY KEY (session_id, seq)
))sql",
        "CREATE INDEX stm_sessions_by_touch ON stm_sessions(last_touched)",
        R"sql(CREATE TABLE ltm_maintenance (
  namespace text PRIMARY KEY,                -- '' = every namespace at once
  last_run timestamptz NOT NULL
))sql"}},
      {4, "decision records chained per namespace, their kept inputs, feedback and configurations",
       PostgresDecisionTables()},
  };
  return migrations;
}

}  // namespace

Status MigratePostgres(pg::Connection& conn, const std::string& name) {
  auto fail = [&](const Status& s) {
    conn.Rollback();
    return s.WithContext("migrating LTM database '" + name + "'");
  };
  LOCOMEM_RETURN_IF_ERROR(conn.Begin());
  if (auto r = conn.Exec("SELECT pg_advisory_xact_lock($1)", {pg::Param::Int(kMigrationLock)}); !r.ok())
    return fail(r.status());
  if (auto r = conn.Exec(
          "CREATE TABLE IF NOT EXISTS schema_migrations (version integer PRIMARY KEY, description text NOT "
          "NULL, applied_at timestamptz NOT NULL DEFAULT now())");
      !r.ok())
    return fail(r.status());
  auto applied = conn.Exec("SELECT COALESCE(MAX(version), 0)::bigint FROM schema_migrations");
  if (!applied.ok()) return fail(applied.status());
  const std::int64_t current = applied->Int(0, 0);
  if (current > kPostgresSchemaVersion) {
    conn.Rollback();
    return FailedPrecondition("LTM database '" + name + "' has schema version " + std::to_string(current) +
                              "; this build of locomem reads versions up to " +
                              std::to_string(kPostgresSchemaVersion) + " only");
  }
  if (current == 0) {
    auto foreign = conn.Exec("SELECT to_regclass('ltm_events') IS NOT NULL");
    if (!foreign.ok()) return fail(foreign.status());
    if (foreign->Bytes(0, 0) == std::string(1, '\1')) {
      conn.Rollback();
      return FailedPrecondition(
          "LTM database '" + name +
          "' has an ltm_events table but no recorded migration: not a locomem LTM store");
    }
  }
  for (const Migration& m : Migrations()) {
    if (m.version <= current) continue;
    for (const char* statement : m.statements) {
      if (auto r = conn.Exec(statement); !r.ok()) return fail(r.status());
    }
    if (auto r = conn.Exec("INSERT INTO schema_migrations(version, description) VALUES ($1, $2)",
                           {pg::Param::Int(m.version), pg::Param::Text(m.description)});
        !r.ok())
      return fail(r.status());
  }
  return conn.Commit();
}

}  // namespace locomem::memory
