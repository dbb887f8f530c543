#include "memory_config.h"

#include <cmath>

#include "locomem/service/config.h"

namespace locomem::memory_service {
namespace {

using service::CheckKeys;
using service::ReadBool;
using service::ReadDouble;
using service::ReadInt;
using service::ReadSeconds;
using service::ReadSize;
using service::ReadString;

Result<memory::SyncMode> ParseSync(const std::string& s, const std::string& where) {
  if (s == "full") return memory::SyncMode::kFull;
  if (s == "normal") return memory::SyncMode::kNormal;
  return InvalidArgument(where + ": sync must be 'full' or 'normal', got '" + s + "'");
}

// The child mapping `key` of `n`, or a null node when `n` is not a map or
// lacks the key: a missing key of a const yaml-cpp node is an "invalid" node
// whose queries throw, so partial sections must never reach the readers.
YAML::Node Child(const YAML::Node& n, const char* key) {
  if (!n.IsDefined() || !n.IsMap()) return YAML::Node();
  const YAML::Node child = n[key];
  return child.IsDefined() ? child : YAML::Node();
}

Status ApplyStm(const YAML::Node& n, const std::string& where, memory::StmConfig* stm) {
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(
      n, {"retention_seconds", "max_entries_per_session", "idle_eviction_seconds", "shards"}, where));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "retention_seconds", &stm->retention_seconds, where));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "max_entries_per_session", &stm->max_entries_per_session, where));
  auto idle = std::chrono::duration_cast<std::chrono::milliseconds>(stm->idle_eviction);
  LOCOMEM_RETURN_IF_ERROR(ReadSeconds(n, "idle_eviction_seconds", &idle, where));
  stm->idle_eviction = idle;
  return ReadSize(n, "shards", &stm->shards, where);
}

Status ApplyLtm(const YAML::Node& n, const std::string& where, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n,
                {"index", "sync", "top_k", "max_top_k", "candidate_multiplier", "frame_rerank_pool",
                 "weights", "penalty", "reinforce", "decay", "prune_below", "hnsw", "busy_timeout_ms"},
                where));
  std::string index(memory::IndexKindName(ltm->index));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "index", &index, where));
  LOCOMEM_ASSIGN_OR_RETURN(ltm->index, memory::ParseIndexKind(index));
  std::string sync = ltm->sync == memory::SyncMode::kFull ? "full" : "normal";
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "sync", &sync, where));
  LOCOMEM_ASSIGN_OR_RETURN(ltm->sync, ParseSync(sync, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "top_k", &ltm->default_top_k, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "max_top_k", &ltm->max_top_k, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "candidate_multiplier", &ltm->candidate_multiplier, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "frame_rerank_pool", &ltm->frame_rerank_pool, where));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "prune_below", &ltm->prune_below, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "busy_timeout_ms", &ltm->busy_timeout_ms, where));
  if (n.IsDefined() && n.IsMap()) {
    const std::string w = where + ".weights";
    const YAML::Node weights = Child(n, "weights");
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(weights, {"similarity", "importance", "confidence"}, w));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "similarity", &ltm->weight_similarity, w));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "importance", &ltm->weight_importance, w));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "confidence", &ltm->weight_confidence, w));

    const std::string p = where + ".penalty";
    const YAML::Node penalty = Child(n, "penalty");
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(penalty, {"discrepancy", "vagueness", "safety_factor"}, p));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "discrepancy", &ltm->penalty_discrepancy, p));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "vagueness", &ltm->penalty_vagueness, p));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "safety_factor", &ltm->penalty_safety_factor, p));

    const std::string r = where + ".reinforce";
    const YAML::Node reinforce = Child(n, "reinforce");
    LOCOMEM_RETURN_IF_ERROR(
        CheckKeys(reinforce, {"after_accesses", "factor", "safety_factor", "max_importance"}, r));
    LOCOMEM_RETURN_IF_ERROR(ReadInt(reinforce, "after_accesses", &ltm->reinforce_after_accesses, r));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "factor", &ltm->reinforce_factor, r));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "safety_factor", &ltm->reinforce_safety_factor, r));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "max_importance", &ltm->max_importance, r));

    const std::string d = where + ".decay";
    const YAML::Node decay = Child(n, "decay");
    LOCOMEM_RETURN_IF_ERROR(
        CheckKeys(decay, {"rate_safety", "rate_routine", "floor_safety", "floor_routine"}, d));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "rate_safety", &ltm->decay_rate_safety, d));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "rate_routine", &ltm->decay_rate_routine, d));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "floor_safety", &ltm->floor_safety, d));
    LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "floor_routine", &ltm->floor_routine, d));

    const std::string h = where + ".hnsw";
    const YAML::Node hnsw = Child(n, "hnsw");
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(hnsw, {"m", "ef_construction", "ef_search", "initial_capacity"}, h));
    LOCOMEM_RETURN_IF_ERROR(ReadSize(hnsw, "m", &ltm->hnsw.m, h));
    LOCOMEM_RETURN_IF_ERROR(ReadSize(hnsw, "ef_construction", &ltm->hnsw.ef_construction, h));
    LOCOMEM_RETURN_IF_ERROR(ReadSize(hnsw, "ef_search", &ltm->hnsw.ef_search, h));
    LOCOMEM_RETURN_IF_ERROR(ReadSize(hnsw, "initial_capacity", &ltm->hnsw.initial_capacity, h));
  }
  return Status::Ok();
}

}  // namespace

static Status ApplyRoot(const YAML::Node& root, const std::string& where, MemoryServiceConfig* c);

Status ApplyYaml(const std::string& yaml_text, const std::string& where, MemoryServiceConfig* c) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, service::ParseYaml(yaml_text, where));
  try {
    return ApplyRoot(root, where, c);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(where + ": " + e.msg);
  }
}

static Status ApplyRoot(const YAML::Node& root, const std::string& where, MemoryServiceConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(root,
                {"listen", "db", "metrics_listen", "max_message_bytes", "maintenance_interval_seconds",
                 "shutdown_grace_seconds", "stm", "ltm", "security"},
                where));
  LOCOMEM_RETURN_IF_ERROR(ReadString(root, "listen", &c->listen, where));
  LOCOMEM_RETURN_IF_ERROR(ReadString(root, "db", &c->db, where));
  LOCOMEM_RETURN_IF_ERROR(ReadString(root, "metrics_listen", &c->metrics_listen, where));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(root, "max_message_bytes", &c->max_message_bytes, where));
  LOCOMEM_RETURN_IF_ERROR(ReadSeconds(root, "maintenance_interval_seconds", &c->maintenance_interval, where));
  LOCOMEM_RETURN_IF_ERROR(ReadSeconds(root, "shutdown_grace_seconds", &c->shutdown_grace, where));
  if (root.IsMap()) {
    LOCOMEM_RETURN_IF_ERROR(ApplyStm(Child(root, "stm"), where + ": stm", &c->stm));
    LOCOMEM_RETURN_IF_ERROR(ApplyLtm(Child(root, "ltm"), where + ": ltm", &c->ltm));
    auto security = security::ParseSecurityConfig(Child(root, "security"));
    if (!security.ok()) return security.status().WithContext(where + ": security");
    c->security = std::move(*security);
  }
  return Status::Ok();
}

Status ApplyYamlFile(const std::string& path, MemoryServiceConfig* config) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, service::LoadYamlFile(path));
  return ApplyYaml(YAML::Dump(root), path, config);
}

Status ApplyEnv(MemoryServiceConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_LISTEN", &c->listen));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_DB", &c->db));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_METRICS_LISTEN", &c->metrics_listen));
  std::string index;
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_INDEX", &index));
  if (!index.empty()) {
    auto kind = memory::ParseIndexKind(index);
    if (!kind.ok()) return kind.status().WithContext("LOCOMEM_MEMORY_INDEX");
    c->ltm.index = *kind;
  }
  std::string sync;
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_SYNC", &sync));
  if (!sync.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(c->ltm.sync, ParseSync(sync, "LOCOMEM_MEMORY_SYNC"));
  }
  double interval = -1;
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY_MAINTENANCE_INTERVAL", &interval));
  if (interval >= 0) {
    c->maintenance_interval =
        std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(interval * 1000)));
  }
  return security::ApplySecurityEnv(c->security);
}

Status Validate(const MemoryServiceConfig& c) {
  if (c.listen.empty()) return InvalidArgument("listen address is empty");
  if (c.db.empty()) return InvalidArgument("db path is empty");
  if (c.max_message_bytes < 1024) return InvalidArgument("max_message_bytes must be >= 1024");
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateStmConfig(c.stm));
  return memory::ValidateLtmConfig(c.ltm);
}

}  // namespace locomem::memory_service
