// Typed configuration of locomem-prediction, loaded once at start.
//
// Precedence: built-in defaults (docs/METHOD.md's table) < YAML file (--config;
// unknown keys are rejected) < environment (LOCOMEM_*) < command-line flags.
// config/prediction.yaml lists every key with its default.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/agent/agent_config.h"
#include "locomem/agent/frames.h"
#include "locomem/config/environment.h"
#include "locomem/config/section.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/security/security_config.h"
#include "locomem/service/remote_memory_config.h"
#include "locomem/status.h"

namespace locomem::prediction {

struct ServerConfig {
  std::string listen = "127.0.0.1:50051";       ///< gRPC; env LOCOMEM_LISTEN
  std::string http_listen = "127.0.0.1:8080";   ///< REST; "" disables; env LOCOMEM_HTTP_LISTEN
  std::size_t max_receive_bytes = 32u << 20;    ///< gRPC request limit (RESOURCE_EXHAUSTED above)
  std::size_t http_max_body_bytes = 32u << 20;  ///< REST body limit (413 above)
  /// REST worker threads. cpp-httplib serves a keep-alive connection on one
  /// thread for its lifetime, so this must cover the concurrent REST
  /// connections: with 8 threads and 32 client connections, 24 waited and
  /// timed out (TRANSPORT errors, p99 15 s); with 64, none did (docs/PERFORMANCE.md).
  int http_threads = 64;
  /// REST connections served at once: the pool grows from http_threads up to
  /// this many threads; more connections wait for one (docs/SECURITY.md,
  /// REST connection handling).
  int http_max_connections = 512;
  int http_max_connections_per_client = 32;              ///< per client address; 0 = no cap
  std::chrono::milliseconds http_header_timeout{10000};  ///< request line + headers (and TLS handshake)
  std::chrono::milliseconds http_io_timeout{5000};       ///< longest silence within a request or response
  double http_min_body_bytes_per_second = 1024;  ///< average body rate after the header timeout; 0 = none
  std::chrono::milliseconds http_keep_alive_timeout{5000};  ///< idle time between two requests
  int workers = 4;  ///< prediction worker threads; env LOCOMEM_WORKERS
  /// Nice value of the worker threads (0-19). Above 0, the threads that
  /// receive calls and admit or shed them run ahead of the workers when the
  /// CPU is saturated, so a flood is refused at once instead of queueing
  /// unread in the transport; env LOCOMEM_WORKER_NICE.
  int worker_nice = 0;
  /// OpenCV's own threads per image operation (process-wide). 1: each image
  /// operation runs on the event's worker, which is fastest because the
  /// workers already run events in parallel (agent/image_threads.h);
  /// env LOCOMEM_IMAGE_THREADS.
  int image_threads = 1;
  std::size_t max_pending = 1024;                    ///< queued events before RESOURCE_EXHAUSTED
  std::chrono::milliseconds default_timeout{30000};  ///< per event when the client sets no deadline
  std::chrono::milliseconds drain_timeout{10000};    ///< graceful shutdown budget
  /// The longest an admitted event may wait for its start (capped by its
  /// deadline); 0 = the deadline alone. With overload_action "shed" an event
  /// that would start later is refused (RESOURCE_EXHAUSTED, Retry-After);
  /// while one waits longer, health is NOT_SERVING.
  std::chrono::milliseconds decision_budget{300};
  /// The budget counts from the event's capture: a live event that arrives
  /// later than its session's recent events (a client-side queue, a slow
  /// link) has that much less of it. Measured per session, so a glasses
  /// clock that is off by a constant does not count (arrival_lateness.h).
  /// Replays never count, nor does anything while max_event_age_seconds is 0
  /// (capture times are then not taken to be on a wall clock).
  bool decision_budget_from_capture = true;
  /// "shed", "fast_path" (answered at once without memory, `degraded` set, at
  /// most `workers` at a time; shed beyond) or "queue" (admission_control.h).
  std::string overload_action = "shed";
  /// Events of one session waiting; more are refused (RESOURCE_EXHAUSTED).
  std::size_t max_queued_per_session = 256;
  /// Events of one principal (token) admitted and not finished; more are refused.
  std::size_t max_outstanding_per_principal = 768;
  /// Events of one StreamPredict admitted and not answered; more are answered
  /// in the stream with RESOURCE_EXHAUSTED.
  int stream_max_outstanding_events = 256;
  /// Results of one StreamPredict waiting for the client to read them; one
  /// more cancels the stream.
  std::size_t stream_max_queued_results = 256;
  /// A stream whose result could not be written for this long is cancelled.
  std::chrono::milliseconds stream_stall_timeout{10000};
  /// Threads of the gRPC server (each call being handled holds one, each
  /// open stream one); a call beyond the cap is refused (RESOURCE_EXHAUSTED).
  int grpc_max_threads = 256;
  /// Calls one HTTP/2 connection may have open at once.
  int grpc_max_concurrent_streams = 100;
  /// gRPC's bandwidth-delay probing, which grows a connection's flow-control
  /// windows to megabytes: off, every call's window stays 64 KiB, so a caller
  /// refused before its message is read (no token) cannot make the server
  /// buffer its body. On for long fat links with large messages.
  bool grpc_bdp_probe = false;
  /// Calls of one principal (token) handled at once, streams included; one
  /// more is refused (RESOURCE_EXHAUSTED): one token holder cannot take
  /// every thread. 0 = no cap.
  std::size_t grpc_max_calls_per_principal = 192;
  /// A unary call whose request message has not arrived this long after its
  /// headers is refused (DEADLINE_EXCEEDED), which frees its thread. 0 = none.
  std::chrono::milliseconds grpc_first_message_timeout{10000};
  /// Speech recognition runs on its own threads before an event takes a
  /// worker: this many (0 = one per core; match speech.pocketsphinx.decoders).
  int speech_workers = 0;
  /// Spoken events waiting for or in recognition; more are shed (503).
  std::size_t speech_max_queued = 64;
  /// The longest a spoken event may wait for a decoder (capped by its
  /// deadline); one that would wait longer is shed (503, "speech_busy").
  /// 0 = the deadline alone.
  std::chrono::milliseconds speech_budget{1000};
  /// Nice value of the speech threads (0-19): recognition yields the CPU to
  /// text events, so a flood of audio does not delay them.
  int speech_nice = 10;
  /// SO_REUSEPORT on both listeners: lets other processes bind the same
  /// ports and share the connections. Off: a second instance cannot start.
  bool reuse_port = false;
  /// Events whose capture time is further ahead of this server's clock are
  /// refused (INVALID_ARGUMENT), replayed or not: one event from the future
  /// would otherwise be "now" for its session and namespace.
  double max_clock_skew_seconds = 300;
  /// Live events older than this are refused; 0 = no bound. Recordings are
  /// sent with `replay` (role admin), which lifts this bound only.
  /// Env LOCOMEM_MAX_EVENT_AGE_SECONDS.
  double max_event_age_seconds = 86400;
};

struct LoggingConfig {
  std::string format = "text";  ///< "text" | "json"; env LOCOMEM_LOG_FORMAT
  std::string level = "info";   ///< spdlog level name; env LOCOMEM_LOG_LEVEL
};

/// Where the service's memory lives: the embedded store, or a remote
/// locomem-memory. Read once from its spelling (`memory.address`, env
/// LOCOMEM_MEMORY, --memory); the remote target is checked by ValidateConfig.
class MemoryAddress {
 public:
  /// The spelling of the embedded store.
  static constexpr std::string_view kEmbeddedName = "embedded";

  /// The embedded store (the default).
  MemoryAddress() = default;
  /// "embedded", else the remote target it spells (HOST:PORT of
  /// locomem-memory, or a gRPC target URI of several replicas:
  /// dns:///HOST:PORT, ipv4:IP:PORT,IP:PORT; remote_memory.h).
  static MemoryAddress FromText(std::string_view text);

  [[nodiscard]] bool embedded() const { return !remote_; }
  /// The remote target; empty for the embedded store.
  [[nodiscard]] const std::string& remote_target() const;
  /// The spelling: "embedded" or the remote target.
  [[nodiscard]] std::string ToString() const;

 private:
  std::optional<std::string> remote_;
};

struct MemoryLinkConfig {
  /// The embedded store or a remote locomem-memory; env LOCOMEM_MEMORY.
  MemoryAddress address;
  /// "" (round_robin for a target URI, pick_first for HOST:PORT), round_robin or pick_first.
  std::string load_balancing;
  std::chrono::milliseconds call_timeout{2000};
  std::chrono::milliseconds probe_interval{1000};
  /// `memory.remote`: TLS/mTLS and the API token of the link to a remote
  /// locomem-memory (remote_memory_config.h; env LOCOMEM_MEMORY_TLS_*,
  /// LOCOMEM_MEMORY_TOKEN[_FILE]). Ignored with the embedded store.
  service::RemoteMemorySecurity remote;
  /// The embedded store (db path: env LOCOMEM_DB; default "locomem-prediction.db").
  memory::EmbeddedMemoryConfig embedded = DefaultEmbedded();

  static memory::EmbeddedMemoryConfig DefaultEmbedded() {
    memory::EmbeddedMemoryConfig c;
    c.db_path = "locomem-prediction.db";
    return c;
  }
};

/// `decisions:`: the decision record of every answer (docs/DECISIONS.md).
struct DecisionsConfig {
  /// Record every answer in the embedded LTM database. With a remote memory
  /// store no records are kept (a warning says so at start).
  bool enabled = true;
  /// The operator's label of this configuration, copied into every record.
  std::string config_version;
  /// Which answers keep their grid and audio bytes beside the record:
  /// "none", "safety_critical" or "all" (memory::KeepInputs).
  std::string keep_inputs = "none";
  /// Kept inputs older than this are pruned (0 = no age limit) ...
  double retention_days = 30;
  /// ... and the oldest beyond this many MiB in all (0 = no size limit).
  std::int64_t inputs_max_mb = 1024;
  /// How often the pruning runs (it also runs at start).
  std::chrono::seconds prune_interval{3600};
  /// SHA-256 of the effective configuration as --print-config prints it
  /// (secrets redacted); set by main(), not a key.
  std::string config_hash;
  /// That configuration's text, stored under its hash so that a replay can
  /// run under it (`locomem decisions replay`); set by main(), not a key.
  std::string config_text;
};

struct PredictionConfig {
  ServerConfig server;
  LoggingConfig logging;
  MemoryLinkConfig memory;
  agent::FrameLimits frames;  ///< decoding limits of the request images
  /// Pipeline, default backend (env LOCOMEM_BACKEND), LLM (env LOCOMEM_LLM_*),
  /// embedders and local backend: parsed by agent::AgentConfigFromYaml.
  agent::AgentConfig agent;
  /// TLS (gRPC and REST ports), API tokens, rate limits: docs/SECURITY.md.
  /// Env LOCOMEM_TLS_*, LOCOMEM_TOKENS_FILE, LOCOMEM_API_TOKENS[_FILE].
  security::SecurityConfig security;
  DecisionsConfig decisions;
};

/// Reads a YAML file over the defaults. INVALID_ARGUMENT in the config format
/// (config/section.h) for unknown keys, wrong types and out-of-range values;
/// NOT_FOUND for a missing file. `recorder` (optional) binds every key for
/// --print-config.
Status LoadConfigFile(const std::string& path, PredictionConfig& cfg, config::Recorder* recorder = nullptr);
/// Same from YAML text (tests; "" = the defaults).
Status LoadConfigText(const std::string& yaml, PredictionConfig& cfg, config::Recorder* recorder = nullptr);
/// Applies the LOCOMEM_* environment variables (empty ones are ignored);
/// called once by main() with the process environment. docs/DEPLOYMENT.md
/// lists every variable.
Status ApplyEnvironment(PredictionConfig& cfg, const config::Environment& env);
/// Cross-field checks after all sources were applied.
Status ValidateConfig(const PredictionConfig& cfg);

/// Splits "HOST:PORT" ("[::1]:50051" for IPv6). INVALID_ARGUMENT otherwise.
Result<std::pair<std::string, int>> SplitHostPort(const std::string& address);

}  // namespace locomem::prediction
