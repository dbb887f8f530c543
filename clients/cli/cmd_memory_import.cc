// `locomem memory import`: site calibration. Imports a labelled walk
// (data.json + images/<id>.jpg) into long-term memory as confirmed events,
// embedded with the embedders of the agent config (--config; the defaults are
// the weight-free local embedders the service uses by default), so a site's
// LTM starts with knowledge of its own ladders, stairs and obstacles; then
// fits the local backend's fusion model on the walk and stores it in the
// namespace (every prediction replica uses it), printing its weights and
// out-of-fold figures.
//
//   locomem memory import --data DIR [--db PATH | --target HOST:PORT] [--namespace NS] [--limit N]
//                         [--config FILE] [--no-fit]
//
// Registered by the `memory` subcommand (cmd_memory.cc) through
// AddMemoryImportCommand(memory_app, exit_code, env).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "agent_config_file.h"
#include "commands.h"
#include "fit_support.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/fusion_fit.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/service/remote_memory.h"
#include "memory_link.h"

namespace locomem::cli {
namespace {

struct ImportArgs {
  std::string data;
  std::string db;
  std::string target;
  std::string ns = "default";
  std::size_t limit = 0;
  int timeout_ms = 10000;
  std::string config;
  bool no_fit = false;
  MemoryLinkFlags link;  ///< TLS / token for --target
};

Result<std::shared_ptr<memory::MemoryBackend>> OpenMemory(const ImportArgs& a) {
  if (!a.target.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(auto remote,
                             ConnectMemoryLink(a.target, std::chrono::milliseconds(a.timeout_ms), a.link));
    if (!remote->Reachable()) return Unavailable("memory service at " + a.target + " is not reachable");
    return std::shared_ptr<memory::MemoryBackend>(remote);
  }
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = a.db;
  LOCOMEM_ASSIGN_OR_RETURN(auto mem, memory::EmbeddedMemory::Open(mc));
  return std::shared_ptr<memory::MemoryBackend>(std::move(mem));
}

int RunImport(const ImportArgs& a, const config::Environment& env) {
  if (a.db.empty() == a.target.empty()) {
    std::cerr << "locomem memory import: give exactly one of --db PATH or --target HOST:PORT\n";
    return 2;
  }
  auto mem = OpenMemory(a);
  if (!mem.ok()) {
    std::cerr << "locomem memory import: " << mem.status().ToString() << "\n";
    return 1;
  }
  auto cfg = LoadAgentConfigFile(a.config, env);
  if (!cfg.ok()) {
    std::cerr << "locomem memory import: " << cfg.status().ToString() << "\n";
    return 2;
  }
  auto te = agent::MakeTextEmbedder(cfg->embedder);
  auto ie = agent::MakeImageEmbedder(cfg->embedder);
  if (!te.ok() || !ie.ok()) {
    std::cerr << "locomem memory import: " << (te.ok() ? ie.status() : te.status()).ToString() << "\n";
    return 1;
  }
  auto backend = agent::local::MakeLocalBackend(cfg->local);
  agent::local::ImportOptions io;
  io.ns = a.ns;
  if (a.limit > 0) io.limit = a.limit;
  auto report = agent::local::ImportLabelledWalk(a.data, **mem, **te, **ie, *backend, io);
  if (!report.ok()) {
    std::cerr << "locomem memory import: " << report.status().ToString() << "\n";
    return report.status().code() == StatusCode::kInvalidArgument ||
                   report.status().code() == StatusCode::kNotFound
               ? 2
               : 1;
  }
  std::cout << "imported " << report->imported << " labelled events (" << report->safety_critical
            << " safety-critical) into namespace '" << a.ns << "'\n";
  if (a.no_fit || a.limit > 0) {
    if (!a.no_fit) std::cout << "no fusion model fitted: --limit imports part of the walk\n";
    return 0;
  }
  agent::local::FusionFitOptions fo;
  fo.place_top_k = cfg->pipeline.place_top_k;
  fo.ltm_top_k = cfg->pipeline.ltm_top_k;
  auto fitted =
      agent::local::FitAndStoreFusionModel(a.data, **mem, a.ns, &memory::EmbeddedMemory::OpenScratch, **te,
                                           **ie, cfg->local, fo, StderrProgress());
  if (!fitted.ok() && fitted.status().code() == StatusCode::kFailedPrecondition) {
    std::cout << "no fusion model fitted (" << fitted.status().message()
              << "); the cold model stays in force for namespace '" << a.ns << "'\n";
    return 0;
  }
  if (!fitted.ok()) {
    std::cerr << "locomem memory import: the events are stored, but the fusion model was not: "
              << fitted.status().ToString() << "\n";
    return 1;
  }
  std::cout << agent::local::FitReportText(fitted->model);
  std::cout << "stored fusion model " << fitted->record.id << " (version " << fitted->record.version
            << ") in namespace '" << a.ns << "'\n";
  return 0;
}

}  // namespace

void AddMemoryImportCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = memory_app.add_subcommand(
      "import",
      "Import a labelled walk (data.json + images/) into LTM as confirmed events (site calibration)");
  cmd->add_option("--data", args->data, "Directory with data.json and images/<id>.jpg")->required();
  auto* db = cmd->add_option("--db", args->db, "SQLite LTM file of an embedded deployment");
  auto* target = cmd->add_option("--target", args->target, "host:port of a running locomem-memory service");
  db->excludes(target);
  cmd->add_option("--namespace", args->ns, "LTM namespace (site)")->capture_default_str();
  cmd->add_option("--limit", args->limit, "Import only the first N events (0 = all)");
  cmd->add_option("--timeout-ms", args->timeout_ms, "Per-call timeout with --target")->capture_default_str();
  cmd->add_option("--config", args->config,
                  "agent YAML (the mapping under a service's `agent:` key): embedders, local backend");
  cmd->add_flag("--no-fit", args->no_fit, "Import the events only; do not fit and store the fusion model");
  AddMemoryLinkOptions(cmd, &args->link, env);
  // `locomem memory --db PATH import ...` and `locomem memory --target HOST:PORT
  // import ...`: the command's own --db / --target count here too, as they
  // do for every other subcommand of `locomem memory`.
  CLI::App* parent = &memory_app;
  cmd->callback([args, parent, &exit_code, &env] {
    ImportArgs a = *args;
    for (const auto& [name, field] : {std::pair{"--db", &a.db}, std::pair{"--target", &a.target}}) {
      const CLI::Option* given = parent->get_option_no_throw(name);
      if (field->empty() && given != nullptr && given->count() > 0) *field = given->as<std::string>();
    }
    exit_code = RunImport(a, env);
  });
}

}  // namespace locomem::cli
