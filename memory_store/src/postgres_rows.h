// How an LTM event and a fitted model travel to and from PostgreSQL
// (postgres_records.cc): the INSERT statements, their parameters in column
// order, and the decoding of a selected row. Internal to locomem_memory_store.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "locomem/memory/ltm_records.h"
#include "locomem/status.h"
#include "locomem/stored_model.h"
#include "locomem/types.h"
#include "postgres_conn.h"

namespace locomem::memory {

/// Parameters of one event's INSERT.
inline constexpr int kEventParams = 21;
/// Events per multi-row INSERT: one round trip each, far below the
/// protocol's 65535 parameters.
inline constexpr std::size_t kInsertChunk = 256;
/// Columns of ltm_models in ReadModel's order.
inline constexpr const char* kModelColumns = "namespace, kind, version, id, body, description, created_at";

/// One event's INSERT (append ON CONFLICT / RETURNING as needed).
std::string InsertEventSql();
/// INSERT of `rows` events in one statement, returning (id, row_id) of each.
std::string MultiRowInsertSql(std::size_t rows);
/// The kEventParams parameters of `e`, with base importance `base` and the
/// embeddings and frame set of `vectors`.
std::vector<pg::Param> EventParams(const LtmEvent& e, double base, const LtmEvent& vectors);
/// Row `i` of a SELECT of kPgEventColumns (+ both embeddings when asked).
Result<RecordRow> ReadRow(const pg::Rows& r, int i, bool with_embeddings);
/// Row `i` of a SELECT of kModelColumns.
StoredModel ReadModel(const pg::Rows& r, int i);

}  // namespace locomem::memory
