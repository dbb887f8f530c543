// The `stm:` and `ltm:` sections, parsed by one function each for every
// service that holds a memory: locomem-memory (top level) and
// locomem-prediction's embedded store (`memory.stm`, `memory.ltm`). Both take
// exactly the same keys (docs/MEMORY.md lists them).
#pragma once

#include "locomem/config/section.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/status.h"

namespace locomem::service {

/// store (process, postgres), postgres_connections, retention_seconds,
/// max_entries_per_session, idle_eviction_seconds, shards.
Status ParseStmSection(const config::Section& section, memory::StmConfig* stm);
/// store, postgres (dsn, connect_timeout_seconds), index, sync, top_k, max_top_k, candidate_multiplier,
/// frame_rerank_pool, prune_below, busy_timeout_ms and the weights/penalty/reinforce/decay/hnsw subsections.
Status ParseLtmSection(const config::Section& section, memory::LtmConfig* ltm);

/// The environment overrides of the `ltm:` section every memory holder
/// honours: LOCOMEM_PG_DSN (ltm.postgres.dsn).
Status ApplyLtmEnv(const config::Environment& env, memory::LtmConfig* ltm);

/// The names of ltm.store, ltm.index and ltm.sync values, for sections and environment overrides.
std::vector<std::pair<std::string, memory::StoreKind>> StoreKindNames();
/// The names of stm.store values.
std::vector<std::pair<std::string, memory::StmStoreKind>> StmStoreKindNames();
std::vector<std::pair<std::string, memory::IndexKind>> IndexKindNames();
std::vector<std::pair<std::string, memory::SyncMode>> SyncModeNames();

}  // namespace locomem::service
