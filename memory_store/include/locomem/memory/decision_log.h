// The decision record's canonical serialisation, its hash chain and the
// readers of the two stores, SQLite and PostgreSQL (locomem/memory/decision.h
// has the record; docs/DECISIONS.md the format).
//
// Thread safety: the functions are pure; a DecisionLog is used from one
// thread at a time.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "locomem/memory/decision.h"
#include "locomem/memory/ltm_config.h"
#include "locomem/status.h"

namespace locomem::memory {

/// The previous hash of a namespace's first record.
inline constexpr std::string_view kGenesisSha256 =
    "0000000000000000000000000000000000000000000000000000000000000000";

/// The canonical body of a record: JSON with sorted keys and shortest
/// round-trip numbers, holding every field except prev_sha256 and
/// record_sha256 (seq and ns are in it, so a record cannot be moved
/// unnoticed). The same record always gives the same bytes.
std::string CanonicalDecisionBody(const DecisionRecord& record);
/// Parses a body (the chain fields are left empty). DATA_LOSS when it is not one.
Result<DecisionRecord> ParseDecisionBody(std::string_view body);
/// The body with "prev_sha256" and "record_sha256" added: one line of `export --format jsonl`.
std::string DecisionJsonLine(const DecisionRecord& record);
/// SHA-256 (hex) of `prev_sha256`, a newline and `body`.
std::string ChainSha256(std::string_view prev_sha256, std::string_view body);

class LtmStore;

/// Records decisions through `store`'s group commit (LtmStore::AddWithDecision,
/// AddDecision), into its system of record (SQLite or PostgreSQL). `store`
/// must outlive the recorder.
std::shared_ptr<DecisionRecorder> MakeLtmDecisionRecorder(LtmStore& store);

/// Opens the decision records of the LTM database at `path` for reading
/// (NOT_FOUND when the file does not exist). It takes no lock: a running
/// service may keep writing (SQLite's WAL lets both proceed).
Result<std::unique_ptr<DecisionLog>> OpenSqliteDecisionLog(const std::string& path);

/// Opens the decision records of the PostgreSQL LTM database `options.dsn`
/// names, on a connection of its own (writers keep writing). It migrates
/// nothing: FAILED_PRECONDITION when the database has no decision tables,
/// UNAVAILABLE when the server cannot be reached.
Result<std::unique_ptr<DecisionLog>> OpenPostgresDecisionLog(const PostgresOptions& options);

}  // namespace locomem::memory
