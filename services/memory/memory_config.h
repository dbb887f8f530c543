// Configuration of locomem-memory: defaults (the paper's values), then the
// YAML file (unknown keys rejected), then LOCOMEM_MEMORY_* environment
// variables, then command-line flags. See docs/MEMORY.md for every key.
#pragma once

#include <chrono>
#include <string>

#include "locomem/config/environment.h"
#include "locomem/config/section.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/security/security_config.h"
#include "locomem/status.h"

namespace locomem::memory_service {

struct MemoryServiceConfig {
  std::string listen = "127.0.0.1:50061";
  std::string db = "locomem-memory.db";
  std::string metrics_listen;  ///< empty = no /metrics endpoint
  int max_message_bytes = 64 * 1024 * 1024;
  /// Background decay + prune; zero disables it (the RPC still works).
  std::chrono::milliseconds maintenance_interval = std::chrono::minutes(5);
  /// In-flight calls get this long to finish at shutdown before being cancelled.
  std::chrono::milliseconds shutdown_grace = std::chrono::seconds(10);
  memory::StmConfig stm;
  memory::LtmConfig ltm;
  /// TLS, API tokens, rate limits (docs/SECURITY.md); defaults: plaintext, access control disabled.
  security::SecurityConfig security;
};

/// Applies the YAML document (text read from `source`) on top of `config`;
/// `recorder` (optional) binds every key for PrintConfig.
Status ApplyYaml(const std::string& yaml_text, const std::string& source, MemoryServiceConfig* config,
                 config::Recorder* recorder = nullptr);
/// Reads the file and applies it (NOT_FOUND when missing).
Status ApplyYamlFile(const std::string& path, MemoryServiceConfig* config,
                     config::Recorder* recorder = nullptr);
/// LOCOMEM_MEMORY_LISTEN, _DB, _METRICS_LISTEN, _INDEX, _SYNC, _MAINTENANCE_INTERVAL (seconds),
/// and the security overrides (LOCOMEM_TLS_*, LOCOMEM_TOKENS_FILE, LOCOMEM_API_TOKENS[_FILE];
/// see security_config.h). Called once by main() with the process environment.
Status ApplyEnv(MemoryServiceConfig* config, const config::Environment& env);
/// Range checks across the whole config.
Status Validate(const MemoryServiceConfig& config);

}  // namespace locomem::memory_service
