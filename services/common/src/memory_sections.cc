#include "locomem/service/memory_sections.h"

namespace locomem::service {

std::vector<std::pair<std::string, memory::IndexKind>> IndexKindNames() {
  return {{"exact", memory::IndexKind::kExact}, {"hnsw", memory::IndexKind::kHnsw}};
}

std::vector<std::pair<std::string, memory::StoreKind>> StoreKindNames() {
  return {{"sqlite", memory::StoreKind::kSqlite}, {"postgres", memory::StoreKind::kPostgres}};
}

Status ApplyLtmEnv(const config::Environment& env, memory::LtmConfig* ltm) {
  return env.Override("LOCOMEM_PG_DSN", &ltm->postgres.dsn);
}

std::vector<std::pair<std::string, memory::SyncMode>> SyncModeNames() {
  return {{"full", memory::SyncMode::kFull}, {"normal", memory::SyncMode::kNormal}};
}

std::vector<std::pair<std::string, memory::StmStoreKind>> StmStoreKindNames() {
  return {{"process", memory::StmStoreKind::kProcess}, {"postgres", memory::StmStoreKind::kPostgres}};
}

Status ParseStmSection(const config::Section& s, memory::StmConfig* stm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"store", "postgres_connections", "retention_seconds",
                                       "max_entries_per_session", "idle_eviction_seconds", "shards"}));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("store", &stm->store, StmStoreKindNames()));
  LOCOMEM_RETURN_IF_ERROR(s.Int("postgres_connections", &stm->postgres_connections, 1, 64));
  LOCOMEM_RETURN_IF_ERROR(s.Double("retention_seconds", &stm->retention_seconds));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_entries_per_session", &stm->max_entries_per_session));
  LOCOMEM_RETURN_IF_ERROR(s.Seconds("idle_eviction_seconds", &stm->idle_eviction));
  return s.Int("shards", &stm->shards);
}

namespace {

Status ParseWeights(const config::Section& s, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"similarity", "importance", "confidence"}));
  LOCOMEM_RETURN_IF_ERROR(s.Double("similarity", &ltm->weight_similarity));
  LOCOMEM_RETURN_IF_ERROR(s.Double("importance", &ltm->weight_importance));
  return s.Double("confidence", &ltm->weight_confidence);
}

Status ParsePenalty(const config::Section& s, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"discrepancy", "vagueness", "safety_factor"}));
  LOCOMEM_RETURN_IF_ERROR(s.Double("discrepancy", &ltm->penalty_discrepancy));
  LOCOMEM_RETURN_IF_ERROR(s.Double("vagueness", &ltm->penalty_vagueness));
  return s.Double("safety_factor", &ltm->penalty_safety_factor);
}

Status ParseReinforce(const config::Section& s, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"after_accesses", "factor", "safety_factor", "max_importance"}));
  LOCOMEM_RETURN_IF_ERROR(s.Int("after_accesses", &ltm->reinforce_after_accesses));
  LOCOMEM_RETURN_IF_ERROR(s.Double("factor", &ltm->reinforce_factor));
  LOCOMEM_RETURN_IF_ERROR(s.Double("safety_factor", &ltm->reinforce_safety_factor));
  return s.Double("max_importance", &ltm->max_importance);
}

Status ParseDecay(const config::Section& s, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"rate_safety", "rate_routine", "floor_safety", "floor_routine"}));
  LOCOMEM_RETURN_IF_ERROR(s.Double("rate_safety", &ltm->decay_rate_safety));
  LOCOMEM_RETURN_IF_ERROR(s.Double("rate_routine", &ltm->decay_rate_routine));
  LOCOMEM_RETURN_IF_ERROR(s.Double("floor_safety", &ltm->floor_safety));
  return s.Double("floor_routine", &ltm->floor_routine);
}

Status ParseHnsw(const config::Section& s, memory::HnswParams* h) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"m", "ef_construction", "ef_search", "initial_capacity"}));
  LOCOMEM_RETURN_IF_ERROR(s.Int("m", &h->m));
  LOCOMEM_RETURN_IF_ERROR(s.Int("ef_construction", &h->ef_construction));
  LOCOMEM_RETURN_IF_ERROR(s.Int("ef_search", &h->ef_search));
  return s.Int("initial_capacity", &h->initial_capacity);
}

Status ParsePostgres(const config::Section& s, memory::PostgresOptions* pg) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"dsn", "connect_timeout_seconds", "max_lag_seconds"}));
  LOCOMEM_RETURN_IF_ERROR(s.Secret("dsn", &pg->dsn));  // may hold a password
  LOCOMEM_RETURN_IF_ERROR(s.Double("max_lag_seconds", &pg->max_lag_seconds, 0.0, 86400.0));
  return s.Int("connect_timeout_seconds", &pg->connect_timeout_seconds, 1, 3600);
}

}  // namespace

Status ParseLtmSection(const config::Section& s, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"index", "sync", "top_k", "max_top_k", "candidate_multiplier",
                                       "frame_rerank_pool", "weights", "penalty", "reinforce", "decay",
                                       "prune_below", "hnsw", "busy_timeout_ms", "store", "postgres"}));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("store", &ltm->store, StoreKindNames()));
  LOCOMEM_RETURN_IF_ERROR(ParsePostgres(s.Child("postgres"), &ltm->postgres));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("index", &ltm->index, IndexKindNames()));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("sync", &ltm->sync, SyncModeNames()));
  LOCOMEM_RETURN_IF_ERROR(s.Int("top_k", &ltm->default_top_k));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_top_k", &ltm->max_top_k));
  LOCOMEM_RETURN_IF_ERROR(s.Int("candidate_multiplier", &ltm->candidate_multiplier));
  LOCOMEM_RETURN_IF_ERROR(s.Int("frame_rerank_pool", &ltm->frame_rerank_pool));
  LOCOMEM_RETURN_IF_ERROR(s.Double("prune_below", &ltm->prune_below));
  LOCOMEM_RETURN_IF_ERROR(s.Int("busy_timeout_ms", &ltm->busy_timeout_ms));
  LOCOMEM_RETURN_IF_ERROR(ParseWeights(s.Child("weights"), ltm));
  LOCOMEM_RETURN_IF_ERROR(ParsePenalty(s.Child("penalty"), ltm));
  LOCOMEM_RETURN_IF_ERROR(ParseReinforce(s.Child("reinforce"), ltm));
  LOCOMEM_RETURN_IF_ERROR(ParseDecay(s.Child("decay"), ltm));
  return ParseHnsw(s.Child("hnsw"), &ltm->hnsw);
}

}  // namespace locomem::service
