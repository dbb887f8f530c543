// locomem-memory: STM per worker session + durable LTM vector store over gRPC.
//
//   locomem-memory [--config FILE] [--listen HOST:PORT] [--db PATH]
//                  [--metrics-listen HOST:PORT] [--index exact|hnsw]
//                  [--tls-cert PEM --tls-key PEM [--tls-client-ca PEM]] [--tokens-file FILE]
//                  [--print-config]
//
// Precedence: defaults < --config YAML < LOCOMEM_MEMORY_* env < flags.
// Exit codes: 0 clean shutdown, 1 runtime failure, 2 bad configuration.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "locomem/config/environment.h"
#include "locomem/logging.h"
#include "locomem/service/security_flags.h"
#include "locomem/signal_watcher.h"
#include "memory_app.h"

int main(int argc, char** argv) {
  // First: block SIGTERM/SIGINT before any thread (gRPC, spdlog) starts.
  locomem::SignalWatcher shutdown;
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-memory");

  CLI::App cli{"locomem-memory: short-term and long-term memory service (gRPC)"};
  std::string config_file, listen, db, metrics_listen, index;
  locomem::service::SecurityFlags security_flags;
  cli.add_option("--config", config_file, "YAML configuration file (see docs/MEMORY.md)")
      ->check(CLI::ExistingFile);
  cli.add_option("--listen", listen, "gRPC listen address HOST:PORT (env LOCOMEM_MEMORY_LISTEN)");
  cli.add_option("--db", db, "SQLite LTM database path (env LOCOMEM_MEMORY_DB)");
  cli.add_option("--metrics-listen", metrics_listen,
                 "Prometheus /metrics address HOST:PORT, empty = off (env LOCOMEM_MEMORY_METRICS_LISTEN)");
  cli.add_option("--index", index, "vector index: exact or hnsw (env LOCOMEM_MEMORY_INDEX)")
      ->check(CLI::IsMember({"exact", "hnsw"}));
  locomem::service::AddSecurityFlags(cli, security_flags, "the gRPC port");
  bool print_config = false;
  cli.add_flag("--print-config", print_config,
               "print the effective configuration (file + environment + flags) as YAML, secrets redacted, "
               "and exit");
  CLI11_PARSE(cli, argc, argv);

  locomem::memory_service::MemoryServiceConfig config;
  locomem::config::Recorder recorder;
  locomem::Status s;
  // Config loading returns Status; the catch is the last line of defence so a
  // malformed file can never abort the process (exit code 2 below).
  try {
    s = config_file.empty() ? locomem::memory_service::ApplyYaml("", "defaults", &config, &recorder)
                            : locomem::memory_service::ApplyYamlFile(config_file, &config, &recorder);
    // The one place this program reads its environment.
    if (s.ok()) s = locomem::memory_service::ApplyEnv(&config, locomem::config::Environment::FromProcess());
  } catch (const std::exception& e) {
    s = locomem::InvalidArgument(config_file + ": " + e.what());
  }
  if (s.ok()) {
    if (!listen.empty()) config.listen = listen;
    if (!db.empty()) config.db = db;
    if (cli.count("--metrics-listen") > 0) config.metrics_listen = metrics_listen;
    if (!index.empty()) config.ltm.index = *locomem::memory::ParseIndexKind(index);
    locomem::service::ApplySecurityFlags(security_flags, config.security);
    s = locomem::memory_service::Validate(config);
  }
  if (!s.ok()) {
    std::fprintf(stderr, "locomem-memory: configuration error: %s\n", s.ToString().c_str());
    return 2;
  }
  if (print_config) {
    std::fputs(recorder.Dump().c_str(), stdout);
    return 0;
  }

  locomem::memory_service::MemoryApp app(std::move(config));
  if (locomem::Status started = app.Start(); !started.ok()) {
    std::fprintf(stderr, "locomem-memory: %s\n", started.ToString().c_str());
    return 1;
  }
  const int signo = shutdown.Wait();
  spdlog::info("received signal {}, shutting down", signo);
  return app.Shutdown().ok() ? 0 : 1;
}
