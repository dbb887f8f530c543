#include "prediction_config.h"

#include <cmath>

#include "locomem/service/config.h"

namespace locomem::prediction {
namespace {

using service::CheckKeys;
using service::ReadBool;
using service::ReadDouble;
using service::ReadInt;
using service::ReadSeconds;
using service::ReadSize;
using service::ReadString;

Status ReadMs(const YAML::Node& n, const char* key, std::chrono::milliseconds* out,
              const std::string& where) {
  std::int64_t ms = out->count();
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, key, &ms, where));
  if (ms < 0) return InvalidArgument(where + "." + key + ": must be >= 0");
  *out = std::chrono::milliseconds(ms);
  return Status::Ok();
}

// The child `key` of mapping `n`, or a null node when absent (never an
// "invalid" node, whose queries throw).
YAML::Node Child(const YAML::Node& n, const char* key) {
  if (!n.IsDefined() || !n.IsMap()) return YAML::Node();
  const YAML::Node child = n[key];
  return child.IsDefined() ? child : YAML::Node();
}

Status ApplyServer(const YAML::Node& n, const std::string& w, ServerConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n,
                {"listen", "http_listen", "max_receive_bytes", "http_max_body_bytes", "http_threads",
                 "workers", "image_threads", "max_pending", "default_timeout_ms", "drain_timeout_ms",
                 "max_clock_skew_seconds", "max_event_age_seconds", "http_max_connections",
                 "http_max_connections_per_client", "http_header_timeout_ms", "http_io_timeout_ms",
                 "http_min_body_bytes_per_second", "http_keep_alive_timeout_ms"},
                w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "http_max_connections", &c->http_max_connections, w));
  LOCOMEM_RETURN_IF_ERROR(
      ReadInt(n, "http_max_connections_per_client", &c->http_max_connections_per_client, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "http_header_timeout_ms", &c->http_header_timeout, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "http_io_timeout_ms", &c->http_io_timeout, w));
  LOCOMEM_RETURN_IF_ERROR(
      ReadDouble(n, "http_min_body_bytes_per_second", &c->http_min_body_bytes_per_second, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "http_keep_alive_timeout_ms", &c->http_keep_alive_timeout, w));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "max_clock_skew_seconds", &c->max_clock_skew_seconds, w));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "max_event_age_seconds", &c->max_event_age_seconds, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "listen", &c->listen, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "http_listen", &c->http_listen, w));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "max_receive_bytes", &c->max_receive_bytes, w));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "http_max_body_bytes", &c->http_max_body_bytes, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "http_threads", &c->http_threads, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "workers", &c->workers, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "image_threads", &c->image_threads, w));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "max_pending", &c->max_pending, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "default_timeout_ms", &c->default_timeout, w));
  return ReadMs(n, "drain_timeout_ms", &c->drain_timeout, w);
}

Status ApplyLogging(const YAML::Node& n, const std::string& w, LoggingConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(n, {"format", "level"}, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "format", &c->format, w));
  return ReadString(n, "level", &c->level, w);
}

// Same keys as locomem-memory's `stm:` section (services/memory/memory_config.cc).
Status ApplyStm(const YAML::Node& n, const std::string& w, memory::StmConfig* stm) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n, {"retention_seconds", "max_entries_per_session", "idle_eviction_seconds", "shards"}, w));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "retention_seconds", &stm->retention_seconds, w));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "max_entries_per_session", &stm->max_entries_per_session, w));
  auto idle = std::chrono::duration_cast<std::chrono::milliseconds>(stm->idle_eviction);
  LOCOMEM_RETURN_IF_ERROR(ReadSeconds(n, "idle_eviction_seconds", &idle, w));
  stm->idle_eviction = idle;
  return ReadSize(n, "shards", &stm->shards, w);
}

// Same keys as locomem-memory's `ltm:` section.
Status ApplyLtm(const YAML::Node& n, const std::string& w, memory::LtmConfig* ltm) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n,
                {"index", "sync", "top_k", "max_top_k", "candidate_multiplier", "frame_rerank_pool",
                 "weights", "penalty", "reinforce", "decay", "prune_below", "busy_timeout_ms"},
                w));
  std::string index(memory::IndexKindName(ltm->index));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "index", &index, w));
  LOCOMEM_ASSIGN_OR_RETURN(ltm->index, memory::ParseIndexKind(index));
  std::string sync = ltm->sync == memory::SyncMode::kFull ? "full" : "normal";
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "sync", &sync, w));
  if (sync != "full" && sync != "normal") return InvalidArgument(w + ": sync must be 'full' or 'normal'");
  ltm->sync = sync == "full" ? memory::SyncMode::kFull : memory::SyncMode::kNormal;
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "top_k", &ltm->default_top_k, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "max_top_k", &ltm->max_top_k, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "candidate_multiplier", &ltm->candidate_multiplier, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "frame_rerank_pool", &ltm->frame_rerank_pool, w));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(n, "prune_below", &ltm->prune_below, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "busy_timeout_ms", &ltm->busy_timeout_ms, w));
  // A missing section is an "invalid" yaml-cpp node whose type queries throw:
  // IsDefined() first, and Child() for the subsections.
  if (!n.IsDefined() || !n.IsMap()) return Status::Ok();
  const YAML::Node weights = Child(n, "weights");
  const std::string ww = w + ".weights";
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(weights, {"similarity", "importance", "confidence"}, ww));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "similarity", &ltm->weight_similarity, ww));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "importance", &ltm->weight_importance, ww));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(weights, "confidence", &ltm->weight_confidence, ww));
  const YAML::Node penalty = Child(n, "penalty");
  const std::string pw = w + ".penalty";
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(penalty, {"discrepancy", "vagueness", "safety_factor"}, pw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "discrepancy", &ltm->penalty_discrepancy, pw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "vagueness", &ltm->penalty_vagueness, pw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(penalty, "safety_factor", &ltm->penalty_safety_factor, pw));
  const YAML::Node reinforce = Child(n, "reinforce");
  const std::string rw = w + ".reinforce";
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(reinforce, {"after_accesses", "factor", "safety_factor", "max_importance"}, rw));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(reinforce, "after_accesses", &ltm->reinforce_after_accesses, rw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "factor", &ltm->reinforce_factor, rw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "safety_factor", &ltm->reinforce_safety_factor, rw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(reinforce, "max_importance", &ltm->max_importance, rw));
  const YAML::Node decay = Child(n, "decay");
  const std::string dw = w + ".decay";
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(decay, {"rate_safety", "rate_routine", "floor_safety", "floor_routine"}, dw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "rate_safety", &ltm->decay_rate_safety, dw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "rate_routine", &ltm->decay_rate_routine, dw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "floor_safety", &ltm->floor_safety, dw));
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(decay, "floor_routine", &ltm->floor_routine, dw));
  return Status::Ok();
}

Status ApplyMemory(const YAML::Node& n, const std::string& w, MemoryLinkConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n, {"address", "db", "call_timeout_ms", "probe_interval_ms", "remote", "stm", "ltm"}, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "address", &c->address, w));
  LOCOMEM_RETURN_IF_ERROR(ReadString(n, "db", &c->embedded.db_path, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "call_timeout_ms", &c->call_timeout, w));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "probe_interval_ms", &c->probe_interval, w));
  if (!n.IsDefined() || !n.IsMap()) return Status::Ok();
  LOCOMEM_RETURN_IF_ERROR(service::ParseRemoteMemorySecurity(Child(n, "remote"), w + ".remote", &c->remote));
  LOCOMEM_RETURN_IF_ERROR(ApplyStm(Child(n, "stm"), w + ".stm", &c->embedded.stm));
  return ApplyLtm(Child(n, "ltm"), w + ".ltm", &c->embedded.ltm);
}

Status ApplyFrames(const YAML::Node& n, const std::string& w, agent::FrameLimits* c) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n, {"max_encoded_bytes", "min_side", "max_side", "max_pixels", "working_side"}, w));
  LOCOMEM_RETURN_IF_ERROR(ReadSize(n, "max_encoded_bytes", &c->max_encoded_bytes, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "min_side", &c->min_side, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "max_side", &c->max_side, w));
  LOCOMEM_RETURN_IF_ERROR(ReadInt(n, "working_side", &c->working_side, w));
  if (c->working_side < 0) return InvalidArgument(w + ": working_side must be >= 0 (0 = full resolution)");
  return ReadInt(n, "max_pixels", &c->max_pixels, w);
}

Status ApplyRoot(const YAML::Node& root, const std::string& where, PredictionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(root, {"server", "logging", "memory", "frames", "agent", "security"}, where));
  if (!root.IsDefined() || !root.IsMap()) return Status::Ok();
  LOCOMEM_RETURN_IF_ERROR(ApplyServer(Child(root, "server"), where + ": server", &cfg.server));
  LOCOMEM_RETURN_IF_ERROR(ApplyLogging(Child(root, "logging"), where + ": logging", &cfg.logging));
  LOCOMEM_RETURN_IF_ERROR(ApplyMemory(Child(root, "memory"), where + ": memory", &cfg.memory));
  LOCOMEM_RETURN_IF_ERROR(ApplyFrames(Child(root, "frames"), where + ": frames", &cfg.frames));
  auto security_cfg = security::ParseSecurityConfig(Child(root, "security"));
  if (!security_cfg.ok()) return security_cfg.status().WithContext(where + ": security");
  cfg.security = std::move(*security_cfg);
  const YAML::Node agent_node = Child(root, "agent");
  if (!agent_node.IsNull()) {
    auto agent_cfg = agent::AgentConfigFromYaml(agent_node);
    if (!agent_cfg.ok()) return agent_cfg.status().WithContext(where + ": agent");
    cfg.agent = std::move(agent_cfg).value();
  }
  // The guard's window is the STM window unless set on its own, so that
  // NoMem and degraded events judge against the same history as STM does.
  if (Child(Child(agent_node, "guard"), "window_seconds").IsNull()) {
    cfg.agent.pipeline.guard_window_seconds = cfg.memory.embedded.stm.retention_seconds;
  }
  return Status::Ok();
}

// yaml-cpp throws on misuse of odd documents; a config error must never
// escape as an exception (the binary reports it and exits with code 2).
Status ApplyRootNoThrow(const YAML::Node& root, const std::string& where, PredictionConfig& cfg) {
  try {
    return ApplyRoot(root, where, cfg);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(where + ": " + e.msg);
  }
}

}  // namespace

Status LoadConfigText(const std::string& yaml, PredictionConfig& cfg) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, service::ParseYaml(yaml, "configuration"));
  return ApplyRootNoThrow(root, "configuration", cfg);
}

Status LoadConfigFile(const std::string& path, PredictionConfig& cfg) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, service::LoadYamlFile(path));
  return ApplyRootNoThrow(root, path, cfg);
}

Status ApplyEnvironment(PredictionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_LISTEN", &cfg.server.listen));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_HTTP_LISTEN", &cfg.server.http_listen));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_WORKERS", &cfg.server.workers));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_IMAGE_THREADS", &cfg.server.image_threads));
  LOCOMEM_RETURN_IF_ERROR(
      service::OverrideFromEnv("LOCOMEM_MAX_EVENT_AGE_SECONDS", &cfg.server.max_event_age_seconds));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_MEMORY", &cfg.memory.address));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_DB", &cfg.memory.embedded.db_path));
  // LOCOMEM_MEMORY_TLS_*; the token (LOCOMEM_MEMORY_TOKEN[_FILE]) is read when connecting.
  LOCOMEM_RETURN_IF_ERROR(service::ApplyRemoteMemorySecurityEnv(&cfg.memory.remote));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_LOG_FORMAT", &cfg.logging.format));
  LOCOMEM_RETURN_IF_ERROR(service::OverrideFromEnv("LOCOMEM_LOG_LEVEL", &cfg.logging.level));
  // LOCOMEM_BACKEND, LOCOMEM_LLM_* (base URL, model, key) and the embedder variables.
  agent::ApplyEnvOverrides(cfg.agent);
  // LOCOMEM_TLS_*, LOCOMEM_TOKENS_FILE (the tokens themselves are read by ServerSecurity::Create).
  return security::ApplySecurityEnv(cfg.security);
}

Result<std::pair<std::string, int>> SplitHostPort(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size())
    return InvalidArgument("'" + address + "' is not HOST:PORT");
  std::string host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  LOCOMEM_ASSIGN_OR_RETURN(const std::int64_t port,
                           service::ParseInt(address.substr(colon + 1), "port of " + address));
  if (port < 0 || port > 65535) return InvalidArgument("'" + address + "': port out of range");
  return std::make_pair(host, static_cast<int>(port));
}

Status ValidateConfig(const PredictionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(SplitHostPort(cfg.server.listen).status().WithContext("server.listen"));
  if (!cfg.server.http_listen.empty())
    LOCOMEM_RETURN_IF_ERROR(SplitHostPort(cfg.server.http_listen).status().WithContext("server.http_listen"));
  if (cfg.server.workers < 1 || cfg.server.workers > 1024)
    return InvalidArgument("server.workers: must be in [1, 1024]");
  if (cfg.server.image_threads < 1 || cfg.server.image_threads > 256)
    return InvalidArgument("server.image_threads: must be in [1, 256]");
  if (cfg.server.http_threads < 1 || cfg.server.http_threads > 1024)
    return InvalidArgument("server.http_threads: must be in [1, 1024]");
  if (cfg.server.max_pending < 1) return InvalidArgument("server.max_pending: must be >= 1");
  if (cfg.server.http_max_connections < cfg.server.http_threads || cfg.server.http_max_connections > 65536)
    return InvalidArgument("server.http_max_connections: must be in [http_threads, 65536]");
  if (cfg.server.http_max_connections_per_client < 0)
    return InvalidArgument("server.http_max_connections_per_client: must be >= 0 (0 = no cap)");
  if (cfg.server.http_header_timeout.count() < 1 || cfg.server.http_io_timeout.count() < 1 ||
      cfg.server.http_keep_alive_timeout.count() < 1)
    return InvalidArgument(
        "server.http_header_timeout_ms, http_io_timeout_ms and http_keep_alive_timeout_ms: must be > 0");
  if (!std::isfinite(cfg.server.http_min_body_bytes_per_second) ||
      cfg.server.http_min_body_bytes_per_second < 0)
    return InvalidArgument("server.http_min_body_bytes_per_second: must be a number >= 0 (0 = none)");
  if (!std::isfinite(cfg.server.max_clock_skew_seconds) || cfg.server.max_clock_skew_seconds < 0)
    return InvalidArgument("server.max_clock_skew_seconds: must be a number >= 0");
  if (!std::isfinite(cfg.server.max_event_age_seconds) || cfg.server.max_event_age_seconds < 0)
    return InvalidArgument("server.max_event_age_seconds: must be a number >= 0 (0 = no bound)");
  if (cfg.server.max_receive_bytes < (64u << 10) || cfg.server.max_receive_bytes > (1u << 30))
    return InvalidArgument("server.max_receive_bytes: must be in [65536, 1 GiB]");
  if (cfg.server.http_max_body_bytes < (64u << 10))
    return InvalidArgument("server.http_max_body_bytes: must be at least 65536");
  if (cfg.server.default_timeout.count() <= 0)
    return InvalidArgument("server.default_timeout_ms: must be > 0");
  if (cfg.logging.format != "text" && cfg.logging.format != "json")
    return InvalidArgument("logging.format: '" + cfg.logging.format + "' is not text or json");
  if (cfg.memory.address != "embedded")
    LOCOMEM_RETURN_IF_ERROR(SplitHostPort(cfg.memory.address).status().WithContext("memory.address"));
  if (cfg.memory.call_timeout.count() <= 0) return InvalidArgument("memory.call_timeout_ms: must be > 0");
  if (cfg.memory.probe_interval.count() <= 0) return InvalidArgument("memory.probe_interval_ms: must be > 0");
  LOCOMEM_RETURN_IF_ERROR(
      service::ValidateRemoteMemorySecurity(cfg.memory.remote).WithContext("memory.remote"));
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateStmConfig(cfg.memory.embedded.stm).WithContext("memory.stm"));
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateLtmConfig(cfg.memory.embedded.ltm).WithContext("memory.ltm"));
  return Status::Ok();
}

}  // namespace locomem::prediction
