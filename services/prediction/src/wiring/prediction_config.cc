#include "locomem/prediction/prediction_config.h"

#include <cmath>

#include "locomem/memory/decision_inputs.h"
#include "locomem/prediction/admission_control.h"
#include "locomem/service/memory_sections.h"

namespace locomem::prediction {

MemoryAddress MemoryAddress::FromText(std::string_view text) {
  MemoryAddress a;
  if (text != kEmbeddedName) a.remote_ = std::string(text);
  return a;
}

const std::string& MemoryAddress::remote_target() const {
  static const std::string kNone;
  return remote_ ? *remote_ : kNone;
}

std::string MemoryAddress::ToString() const {
  return remote_ ? *remote_ : std::string(kEmbeddedName);
}
namespace {

using config::Section;

Status ApplyServer(const Section& s, ServerConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"listen",
                                       "http_listen",
                                       "max_receive_bytes",
                                       "http_max_body_bytes",
                                       "http_threads",
                                       "workers",
                                       "worker_nice",
                                       "image_threads",
                                       "max_pending",
                                       "default_timeout_ms",
                                       "drain_timeout_ms",
                                       "max_clock_skew_seconds",
                                       "max_event_age_seconds",
                                       "http_max_connections",
                                       "http_max_connections_per_client",
                                       "http_header_timeout_ms",
                                       "http_io_timeout_ms",
                                       "http_min_body_bytes_per_second",
                                       "http_keep_alive_timeout_ms",
                                       "decision_budget_ms",
                                       "decision_budget_from_capture",
                                       "stream_max_queued_results",
                                       "stream_stall_timeout_ms",
                                       "grpc_max_threads",
                                       "grpc_max_concurrent_streams",
                                       "grpc_bdp_probe",
                                       "reuse_port",
                                       "overload_action",
                                       "max_queued_per_session",
                                       "max_outstanding_per_principal",
                                       "stream_max_outstanding_events",
                                       "grpc_max_calls_per_principal",
                                       "grpc_first_message_timeout_ms",
                                       "speech_workers",
                                       "speech_max_queued",
                                       "speech_nice",
                                       "speech_budget_ms"}));
  LOCOMEM_RETURN_IF_ERROR(s.String("listen", &c->listen));
  LOCOMEM_RETURN_IF_ERROR(s.String("http_listen", &c->http_listen));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_receive_bytes", &c->max_receive_bytes));
  LOCOMEM_RETURN_IF_ERROR(s.Int("http_max_body_bytes", &c->http_max_body_bytes));
  LOCOMEM_RETURN_IF_ERROR(s.Int("http_threads", &c->http_threads));
  LOCOMEM_RETURN_IF_ERROR(s.Int("http_max_connections", &c->http_max_connections));
  LOCOMEM_RETURN_IF_ERROR(s.Int("http_max_connections_per_client", &c->http_max_connections_per_client));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("http_header_timeout_ms", &c->http_header_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("http_io_timeout_ms", &c->http_io_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Double("http_min_body_bytes_per_second", &c->http_min_body_bytes_per_second));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("http_keep_alive_timeout_ms", &c->http_keep_alive_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Int("workers", &c->workers));
  LOCOMEM_RETURN_IF_ERROR(s.Int("worker_nice", &c->worker_nice, 0, 19));
  LOCOMEM_RETURN_IF_ERROR(s.Int("image_threads", &c->image_threads));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_pending", &c->max_pending));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("default_timeout_ms", &c->default_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("drain_timeout_ms", &c->drain_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("decision_budget_ms", &c->decision_budget));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("decision_budget_from_capture", &c->decision_budget_from_capture));
  LOCOMEM_RETURN_IF_ERROR(s.Int("stream_max_queued_results", &c->stream_max_queued_results));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("stream_stall_timeout_ms", &c->stream_stall_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Int("grpc_max_threads", &c->grpc_max_threads, 8, 65536));
  LOCOMEM_RETURN_IF_ERROR(s.Int("grpc_max_concurrent_streams", &c->grpc_max_concurrent_streams, 1, 1 << 20));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("grpc_bdp_probe", &c->grpc_bdp_probe));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("reuse_port", &c->reuse_port));
  LOCOMEM_RETURN_IF_ERROR(s.String("overload_action", &c->overload_action));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_queued_per_session", &c->max_queued_per_session, 1));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_outstanding_per_principal", &c->max_outstanding_per_principal, 1));
  LOCOMEM_RETURN_IF_ERROR(s.Int("stream_max_outstanding_events", &c->stream_max_outstanding_events, 1));
  LOCOMEM_RETURN_IF_ERROR(s.Int("grpc_max_calls_per_principal", &c->grpc_max_calls_per_principal, 0));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("grpc_first_message_timeout_ms", &c->grpc_first_message_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Int("speech_workers", &c->speech_workers, 0, 64));
  LOCOMEM_RETURN_IF_ERROR(s.Int("speech_max_queued", &c->speech_max_queued, 1));
  LOCOMEM_RETURN_IF_ERROR(s.Int("speech_nice", &c->speech_nice, 0, 19));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("speech_budget_ms", &c->speech_budget));
  LOCOMEM_RETURN_IF_ERROR(s.Double("max_clock_skew_seconds", &c->max_clock_skew_seconds));
  return s.Double("max_event_age_seconds", &c->max_event_age_seconds);
}

Status ApplyLogging(const Section& s, LoggingConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"format", "level"}));
  LOCOMEM_RETURN_IF_ERROR(s.String("format", &c->format));
  return s.String("level", &c->level);
}

Status ApplyMemory(const Section& s, MemoryLinkConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys(
      {"address", "load_balancing", "db", "call_timeout_ms", "probe_interval_ms", "remote", "stm", "ltm"}));
  std::string address = c->address.ToString();
  LOCOMEM_RETURN_IF_ERROR(s.String("address", &address));
  c->address = MemoryAddress::FromText(address);
  s.Bind("address", [c] { return YAML::Node(c->address.ToString()); });
  LOCOMEM_RETURN_IF_ERROR(s.String("load_balancing", &c->load_balancing));
  LOCOMEM_RETURN_IF_ERROR(s.String("db", &c->embedded.db_path));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("call_timeout_ms", &c->call_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("probe_interval_ms", &c->probe_interval));
  LOCOMEM_RETURN_IF_ERROR(service::ParseRemoteMemorySection(s.Child("remote"), &c->remote));
  // The embedded store takes exactly locomem-memory's stm:/ltm: keys.
  LOCOMEM_RETURN_IF_ERROR(service::ParseStmSection(s.Child("stm"), &c->embedded.stm));
  return service::ParseLtmSection(s.Child("ltm"), &c->embedded.ltm);
}

Status ApplyFrames(const Section& s, agent::FrameLimits* c) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"max_encoded_bytes", "min_side", "max_side", "max_pixels", "working_side"}));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_encoded_bytes", &c->max_encoded_bytes));
  LOCOMEM_RETURN_IF_ERROR(s.Int("min_side", &c->min_side));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_side", &c->max_side));
  LOCOMEM_RETURN_IF_ERROR(s.Int("working_side", &c->working_side, 0));  // 0 = full resolution
  return s.Int("max_pixels", &c->max_pixels);
}

Status ApplyDecisions(const Section& s, DecisionsConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys(
      {"enabled", "config_version", "keep_inputs", "retention_days", "inputs_max_mb", "prune_interval_s"}));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("enabled", &c->enabled));
  LOCOMEM_RETURN_IF_ERROR(s.String("keep_inputs", &c->keep_inputs));
  LOCOMEM_RETURN_IF_ERROR(s.Double("retention_days", &c->retention_days));
  LOCOMEM_RETURN_IF_ERROR(s.Int("inputs_max_mb", &c->inputs_max_mb, 0));
  int prune_s = static_cast<int>(c->prune_interval.count());
  LOCOMEM_RETURN_IF_ERROR(s.Int("prune_interval_s", &prune_s, 1));
  c->prune_interval = std::chrono::seconds(prune_s);
  // prune_s is a local: print the kept value.
  s.Bind("prune_interval_s", [c] { return YAML::Node(c->prune_interval.count()); });
  return s.String("config_version", &c->config_version);
}

Status ApplyRoot(const Section& root, PredictionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(
      root.CheckKeys({"server", "logging", "memory", "frames", "agent", "security", "decisions"}));
  LOCOMEM_RETURN_IF_ERROR(ApplyDecisions(root.Child("decisions"), &cfg.decisions));
  LOCOMEM_RETURN_IF_ERROR(ApplyServer(root.Child("server"), &cfg.server));
  LOCOMEM_RETURN_IF_ERROR(ApplyLogging(root.Child("logging"), &cfg.logging));
  LOCOMEM_RETURN_IF_ERROR(ApplyMemory(root.Child("memory"), &cfg.memory));
  LOCOMEM_RETURN_IF_ERROR(ApplyFrames(root.Child("frames"), &cfg.frames));
  LOCOMEM_RETURN_IF_ERROR(security::ParseSecuritySection(root.Child("security"), &cfg.security));
  const Section agent = root.Child("agent");
  LOCOMEM_RETURN_IF_ERROR(agent::ParseAgentSection(agent, &cfg.agent));
  // The guard's window is the STM window unless set on its own, so that
  // NoMem and degraded events judge against the same history as STM does.
  if (!agent.Child("guard").Has("window_seconds")) {
    cfg.agent.pipeline.guard_window_seconds = cfg.memory.embedded.stm.retention_seconds;
  }
  return Status::Ok();
}

}  // namespace

Status LoadConfigText(const std::string& yaml, PredictionConfig& cfg, config::Recorder* recorder) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::ParseYaml(yaml, ""));
  return ApplyRoot(Section::Root(root, "", recorder), cfg);
}

Status LoadConfigFile(const std::string& path, PredictionConfig& cfg, config::Recorder* recorder) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::LoadYamlFile(path));
  return ApplyRoot(Section::Root(root, path, recorder), cfg);
}

Status ApplyEnvironment(PredictionConfig& cfg, const config::Environment& env) {
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_LISTEN", &cfg.server.listen));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_HTTP_LISTEN", &cfg.server.http_listen));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_WORKERS", &cfg.server.workers));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_WORKER_NICE", &cfg.server.worker_nice));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_IMAGE_THREADS", &cfg.server.image_threads));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MAX_EVENT_AGE_SECONDS", &cfg.server.max_event_age_seconds));
  int budget_ms = static_cast<int>(cfg.server.decision_budget.count());
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_DECISION_BUDGET_MS", &budget_ms));
  cfg.server.decision_budget = std::chrono::milliseconds(budget_ms);
  int speech_budget_ms = static_cast<int>(cfg.server.speech_budget.count());
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_SPEECH_BUDGET_MS", &speech_budget_ms));
  cfg.server.speech_budget = std::chrono::milliseconds(speech_budget_ms);
  if (const std::string memory = env.NonEmpty("LOCOMEM_MEMORY"); !memory.empty())
    cfg.memory.address = MemoryAddress::FromText(memory);
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_DB", &cfg.memory.embedded.db_path));
  LOCOMEM_RETURN_IF_ERROR(service::ApplyLtmEnv(env, &cfg.memory.embedded.ltm));
  // LOCOMEM_MEMORY_TLS_* and the token LOCOMEM_MEMORY_TOKEN[_FILE].
  LOCOMEM_RETURN_IF_ERROR(service::ApplyRemoteMemorySecurityEnv(&cfg.memory.remote, env));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_LOG_FORMAT", &cfg.logging.format));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_LOG_LEVEL", &cfg.logging.level));
  // LOCOMEM_BACKEND, LOCOMEM_LLM_*, LOCOMEM_EMBED_*, LOCOMEM_ASR_*, OPENAI_API_KEY.
  LOCOMEM_RETURN_IF_ERROR(agent::ApplyEnvOverrides(cfg.agent, env));
  // LOCOMEM_TLS_*, LOCOMEM_TOKENS_FILE, LOCOMEM_API_TOKENS[_FILE].
  return security::ApplySecurityEnv(cfg.security, env);
}

Result<std::pair<std::string, int>> SplitHostPort(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size())
    return InvalidArgument("'" + address + "' is not HOST:PORT");
  std::string host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const auto port = config::ParseInt(address.substr(colon + 1));
  if (!port) return InvalidArgument("'" + address + "': port is not a number");
  if (*port < 0 || *port > 65535) return InvalidArgument("'" + address + "': port out of range");
  return std::make_pair(host, static_cast<int>(*port));
}

Status ValidateConfig(const PredictionConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(SplitHostPort(cfg.server.listen).status().WithContext("server.listen"));
  if (!cfg.server.http_listen.empty())
    LOCOMEM_RETURN_IF_ERROR(SplitHostPort(cfg.server.http_listen).status().WithContext("server.http_listen"));
  if (cfg.server.workers < 1 || cfg.server.workers > 1024)
    return InvalidArgument("server.workers: must be in [1, 1024]");
  if (!memory::KeepInputsFromName(cfg.decisions.keep_inputs))
    return InvalidArgument("decisions.keep_inputs: '" + cfg.decisions.keep_inputs +
                           "' is not one of none, safety_critical, all");
  if (cfg.decisions.retention_days < 0)
    return InvalidArgument("decisions.retention_days: must be >= 0 (0 = no age limit)");
  if (cfg.server.worker_nice < 0 || cfg.server.worker_nice > 19)
    return InvalidArgument("server.worker_nice: must be in [0, 19]");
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
  if (cfg.server.decision_budget.count() < 0)
    return InvalidArgument("server.decision_budget_ms: must be >= 0 (0 = the deadline alone)");
  if (!OverloadActionFromName(cfg.server.overload_action))
    return InvalidArgument("server.overload_action: '" + cfg.server.overload_action +
                           "' is not shed, fast_path or queue");
  if (cfg.server.speech_budget.count() < 0)
    return InvalidArgument("server.speech_budget_ms: must be >= 0 (0 = the deadline alone)");
  if (cfg.server.grpc_first_message_timeout.count() < 0)
    return InvalidArgument("server.grpc_first_message_timeout_ms: must be >= 0 (0 = none)");
  if (cfg.server.stream_max_queued_results < 1)
    return InvalidArgument("server.stream_max_queued_results: must be >= 1");
  if (cfg.server.stream_stall_timeout.count() <= 0)
    return InvalidArgument("server.stream_stall_timeout_ms: must be > 0");
  if (cfg.logging.format != "text" && cfg.logging.format != "json")
    return InvalidArgument("logging.format: '" + cfg.logging.format + "' is not text or json");
  if (!cfg.memory.address.embedded())
    LOCOMEM_RETURN_IF_ERROR(
        service::ValidateMemoryTarget(cfg.memory.address.remote_target(), cfg.memory.load_balancing)
            .WithContext("memory.address"));
  if (cfg.memory.call_timeout.count() <= 0) return InvalidArgument("memory.call_timeout_ms: must be > 0");
  if (cfg.memory.probe_interval.count() <= 0) return InvalidArgument("memory.probe_interval_ms: must be > 0");
  LOCOMEM_RETURN_IF_ERROR(
      service::ValidateRemoteMemorySecurity(cfg.memory.remote).WithContext("memory.remote"));
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateStmConfig(cfg.memory.embedded.stm).WithContext("memory.stm"));
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateLtmConfig(cfg.memory.embedded.ltm).WithContext("memory.ltm"));
  return Status::Ok();
}

}  // namespace locomem::prediction
