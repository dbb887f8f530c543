// Short-term memory in PostgreSQL (`stm.store: postgres`): every memory
// replica reads and appends the same sessions, so a session keeps its STM
// whichever replica, and whichever prediction replica, serves its next event.
//
// Tables (migration 3 of postgres_schema.cc, applied by Open as the LTM's
// are): stm_sessions (one row per session: the per-session sequence
// `appended`, the newest capture time, the last touch by the database's
// clock) and stm_entries (session, seq, the entry). Both are UNLOGGED: STM is
// a 45-second window that is rebuilt by the next events, so it is not worth a
// WAL write and an fsync per event; PostgreSQL empties UNLOGGED tables after
// a crash of the database server (not after a clean restart or a replica's
// death), which costs the sessions their window, never an LTM event.
//
// Per-session ordering across replicas is one statement per append: the
// session row is upserted only when the entry is not older than the
// session's newest (INSERT ... ON CONFLICT DO UPDATE ... WHERE), which takes
// the row's lock, so two replicas appending to one session are serialised by
// the database and an entry that would go backwards is refused with
// FAILED_PRECONDITION whichever replica sends it. The entry's seq is the
// session's new `appended`, so STM order is capture order, and
// StmContext::session_events comes from the same row.
//
// Connections: StmConfig::postgres_connections, opened at start; a call
// waits for a free one. A lost connection is re-established on the next call
// (the call that saw it fails with UNAVAILABLE, nothing half-written: each
// change is one statement).
#pragma once

#include <memory>

#include "locomem/memory/ltm_config.h"
#include "locomem/memory/stm.h"
#include "locomem/status.h"

namespace locomem::memory {

class StmStore;

/// Connects, migrates (postgres_schema.cc) and returns the shared STM.
/// INVALID_ARGUMENT without a DSN; UNAVAILABLE when the server cannot be reached.
Result<std::unique_ptr<StmStore>> OpenPostgresStm(const StmConfig& config, const PostgresOptions& postgres);

}  // namespace locomem::memory
