// The decision record's canonical serialisation, its hash chain and the
// SQLite reader (locomem/memory/decision.h has the record; docs/DECISIONS.md
// the format).
//
// Thread safety: the functions are pure; a DecisionLog is used from one
// thread at a time.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "locomem/memory/decision.h"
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
/// AddDecision). `store` must outlive the recorder. Null when the store's
/// system of record keeps no decision records (only SQLite LTM files do): a
/// record it refused would fail the event it describes.
std::shared_ptr<DecisionRecorder> MakeLtmDecisionRecorder(LtmStore& store);

/// Opens the decision records of the LTM database at `path` for reading
/// (NOT_FOUND when the file does not exist). It takes no lock: a running
/// service may keep writing (SQLite's WAL lets both proceed).
Result<std::unique_ptr<DecisionLog>> OpenSqliteDecisionLog(const std::string& path);

}  // namespace locomem::memory
