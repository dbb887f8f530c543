// The LTM database schema and its version check.
//
// Version history:
//   1: schema_version, namespaces, events (embeddings as float32 BLOBs).
#pragma once

#include <string>

#include "sqlite_db.h"

namespace locomem::memory {

inline constexpr int kLtmSchemaVersion = 1;

/// Creates the schema in an empty database, or checks that an existing one
/// has exactly kLtmSchemaVersion. FAILED_PRECONDITION with a message naming
/// the file and both versions when it does not, or when the file holds
/// tables but is not a locomem LTM database.
Status EnsureLtmSchema(sqlite::Database& db, const std::string& path);

}  // namespace locomem::memory
