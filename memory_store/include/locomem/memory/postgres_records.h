// LtmRecords over PostgreSQL 15 (libpq): the LTM's system of record when
// `ltm.store: postgres`, shared by every process that opens the database.
//
// Tables (all prefixed ltm_): ltm_namespaces, ltm_events (embeddings and
// frame sets as float32 bytea), ltm_models, ltm_decisions and the tables
// beside it (the decision records, written in the event's transaction;
// postgres_decisions.h), ltm_changes (every insert,
// update and delete of an event, numbered in commit order: each write takes
// one advisory lock before numbering its changes, and NOTIFYs channel
// `ltm_changes` at commit), and schema_migrations, one row
// per applied migration (version, description, applied_at). Open() applies
// the missing migrations in order, in one transaction under a
// transaction-level advisory lock, so processes opening one database at the
// same time migrate it once; a database with a migration newer than this
// build knows is refused (FAILED_PRECONDITION). Re-opening is idempotent.
//
// Every statement is parameterised (PQexecParams / PQexecPrepared): ids,
// namespaces, commands and summaries reach the server as values, never as
// SQL. Every write is one transaction, committed before the call returns;
// durability is the server's (synchronous_commit, its WAL and fsync).
//
// Connection: PostgresOptions::dsn, any libpq connection string or URI,
// including the TLS keywords (sslmode, sslrootcert, sslcert, sslkey) and a
// password file (passfile). connect_timeout defaults to
// PostgresOptions::connect_timeout_seconds when the DSN names none. A broken
// connection is re-established on the next call (the call that saw it fails
// with UNAVAILABLE).
#pragma once

#include <memory>
#include <string>

#include "locomem/memory/ltm_config.h"
#include "locomem/memory/ltm_records.h"
#include "locomem/status.h"

namespace locomem::memory {

/// The newest migration this build applies to a PostgreSQL LTM database.
inline constexpr int kPostgresSchemaVersion = 4;

/// Connects, migrates and returns the records. UNAVAILABLE when the server
/// cannot be reached or refuses the login (libpq's message, without the
/// password), FAILED_PRECONDITION for a newer schema or foreign tables.
Result<std::unique_ptr<LtmRecords>> OpenPostgresRecords(const PostgresOptions& options);

/// The DSN with any password value replaced by "***", for logs and messages.
std::string RedactDsn(const std::string& dsn);

}  // namespace locomem::memory
