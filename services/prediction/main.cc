// locomem-prediction: the prediction service (gRPC + REST) around agent/.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "locomem/agent/backend_kind.h"
#include "locomem/agent/local/fusion_model.h"
#include "locomem/config/environment.h"
#include "locomem/digest.h"
#include "locomem/logging.h"
#include "locomem/prediction/app.h"
#include "locomem/prediction/prediction_config.h"
#include "locomem/service/security_flags.h"
#include "locomem/signal_watcher.h"

int main(int argc, char** argv) {
  using locomem::prediction::PredictionConfig;
  CLI::App cli{
      "locomem-prediction: locomotion-mode prediction service (gRPC PredictionService + REST gateway)"};
  std::string config_file, listen, http_listen, memory, db, backend, log_format, log_level;
  locomem::service::SecurityFlags security_flags;
  int workers = 0;
  cli.add_option("--config", config_file, "YAML configuration file (unknown keys are rejected)");
  cli.add_option("--listen", listen, "gRPC address HOST:PORT (default 127.0.0.1:50051; env LOCOMEM_LISTEN)");
  cli.add_option("--http-listen", http_listen,
                 "REST address HOST:PORT, or 'off' (default 127.0.0.1:8080; env LOCOMEM_HTTP_LISTEN)");
  cli.add_option("--memory", memory,
                 "'embedded' (default), HOST:PORT of locomem-memory, or a gRPC target URI of several "
                 "replicas, e.g. dns:///memory:50051 or ipv4:10.0.0.5:50051,10.0.0.6:50051 (round_robin; "
                 "env LOCOMEM_MEMORY)");
  cli.add_option("--db", db, "SQLite file of the embedded store (env LOCOMEM_DB)");
  cli.add_option("--backend", backend,
                 "default perception backend: local | openai | cascade (env LOCOMEM_BACKEND)");
  cli.add_option("--workers", workers, "prediction worker threads (env LOCOMEM_WORKERS)")
      ->check(CLI::Range(1, 1024));
  cli.add_option("--log-format", log_format, "text | json (env LOCOMEM_LOG_FORMAT)");
  cli.add_option("--log-level", log_level, "trace | debug | info | warn | error (env LOCOMEM_LOG_LEVEL)");
  locomem::service::AddSecurityFlags(cli, security_flags, "the gRPC and REST ports");
  bool print_config = false;
  cli.add_flag("--print-config", print_config,
               "print the effective configuration (file + environment + flags) as YAML, secrets redacted, "
               "and exit");
  CLI11_PARSE(cli, argc, argv);

  PredictionConfig cfg;
  locomem::config::Recorder recorder;
  auto fail = [](const locomem::Status& s) {
    std::fprintf(stderr, "locomem-prediction: %s\n", s.ToString().c_str());
    return 2;
  };
  if (auto s = config_file.empty() ? locomem::prediction::LoadConfigText("", cfg, &recorder)
                                   : locomem::prediction::LoadConfigFile(config_file, cfg, &recorder);
      !s.ok())
    return fail(s);
  // The one place this program reads its environment.
  if (auto s = locomem::prediction::ApplyEnvironment(cfg, locomem::config::Environment::FromProcess());
      !s.ok())
    return fail(s);
  if (!listen.empty()) cfg.server.listen = listen;
  if (!http_listen.empty()) cfg.server.http_listen = http_listen == "off" ? "" : http_listen;
  if (!memory.empty()) cfg.memory.address = locomem::prediction::MemoryAddress::FromText(memory);
  if (!db.empty()) cfg.memory.embedded.db_path = db;
  if (!backend.empty()) {
    auto kind = locomem::agent::ParseBackendKind(backend, "--backend");
    if (!kind.ok()) return fail(kind.status());
    cfg.agent.backend = *kind;
  }
  if (workers > 0) cfg.server.workers = workers;
  if (!log_format.empty()) cfg.logging.format = log_format;
  if (!log_level.empty()) cfg.logging.level = log_level;
  locomem::service::ApplySecurityFlags(security_flags, cfg.security);
  if (auto s = locomem::prediction::ValidateConfig(cfg); !s.ok()) return fail(s);
  // Every decision record names the configuration it was answered under.
  cfg.decisions.config_text = recorder.Dump();
  cfg.decisions.config_hash = locomem::Sha256Hex(cfg.decisions.config_text);
  if (print_config) {
    std::fputs(recorder.Dump().c_str(), stdout);
    // Which fusion model answers: the namespace's model stored in LTM
    // (`locomem memory import`, `locomem memory model show`), else this one.
    const auto& cold = cfg.agent.local.fusion_model ? *cfg.agent.local.fusion_model
                                                    : locomem::agent::local::ColdDefaultFusionModel();
    std::printf("# fusion model where the namespace has none stored in LTM: %s\n", cold.Describe().c_str());
    return 0;
  }
  if (auto s = locomem::ConfigureLogging("locomem-prediction", cfg.logging.format, cfg.logging.level);
      !s.ok())
    return fail(s);

  // Before any other thread exists, so that all of them inherit the blocked mask.
  locomem::SignalWatcher shutdown;
  locomem::prediction::App app(cfg);
  if (auto s = app.Start(); !s.ok()) {
    spdlog::critical("cannot start: {}", s.ToString());
    return 1;
  }
  const int sig = shutdown.Wait();
  spdlog::info("received signal {}", sig);
  app.Shutdown();
  return 0;
}
