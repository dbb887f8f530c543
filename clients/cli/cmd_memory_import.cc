// `locomem memory import`: site calibration. Imports a labelled walk
// (data.json + images/<id>.jpg) into long-term memory as confirmed events,
// embedded by agent::Agent built from the agent config (--config; the defaults are
// the weight-free local embedders the service uses by default), so a site's
// LTM starts with knowledge of its own ladders, stairs and obstacles; then
// fits the local backend's fusion model on the walk and stores it in the
// namespace (every prediction replica uses it), printing its weights and
// out-of-fold figures.
//
//   locomem memory [--db PATH | --target HOST:PORT] import --data DIR [--namespace NS] [--limit N]
//                  [--config FILE] [--no-fit]
//
// The memory is the group's (--db / --target and the link flags of `locomem
// memory`, memory_link.h), given before or after `import`, as for every other
// subcommand. Registered by the `memory` subcommand (cmd_memory.cc) through
// AddMemoryImportCommand(memory_app, options, exit_code, env).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "agent_config_file.h"
#include "commands.h"
#include "fit_support.h"
#include "locomem/agent/agent.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/fusion_fit.h"
#include "locomem/memory/embedded_memory.h"
#include "memory_link.h"

namespace locomem::cli {
namespace {

struct ImportArgs {
  std::string data;
  std::string ns = "default";
  std::size_t limit = 0;
  std::optional<int> timeout_ms;  ///< --timeout-ms: the deadline for --target in ms, over --timeout
  std::string config;
  bool no_fit = false;
};

// The import writes many events: a service that cannot be reached is reported
// before any work instead of failing on the first write.
Result<std::shared_ptr<memory::MemoryBackend>> OpenImportMemory(const MemoryOptions& o) {
  LOCOMEM_ASSIGN_OR_RETURN(auto mem, OpenMemory(o));
  if (!o.target.empty() && !mem->Reachable())
    return Unavailable("memory service at " + o.target + " is not reachable");
  return mem;
}

int RunImport(const ImportArgs& a, const MemoryOptions& memory_options, const config::Environment& env) {
  auto mem = OpenImportMemory(memory_options);
  if (!mem.ok()) {
    std::cerr << "locomem memory import: " << mem.status().ToString() << "\n";
    return mem.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  auto cfg = LoadAgentConfigFile(a.config, env);
  if (!cfg.ok()) {
    std::cerr << "locomem memory import: " << cfg.status().ToString() << "\n";
    return 2;
  }
  // The agent the service would build from this config, so that the stored
  // embeddings are the ones its queries compare with. Importing runs the
  // local backend whatever the config answers with.
  agent::AgentConfig agent_config = *cfg;
  agent_config.backend = agent::BackendKind::kLocal;
  agent::AgentOptions agent_options;
  agent_options.memory = *mem;
  auto built = agent::Agent::Create(agent_config, std::move(agent_options));
  if (!built.ok()) {
    std::cerr << "locomem memory import: " << built.status().ToString() << "\n";
    return built.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  const agent::Agent& agent = **built;
  agent::local::ImportOptions io;
  io.ns = a.ns;
  if (a.limit > 0) io.limit = a.limit;
  auto report = agent::local::ImportLabelledWalk(a.data, **mem, *agent.text_embedder(),
                                                 *agent.image_embedder(), *agent.backend(), io);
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
  auto fitted = agent::local::FitAndStoreFusionModel(
      a.data, **mem, a.ns, &memory::EmbeddedMemory::OpenScratch, *agent.text_embedder(),
      *agent.image_embedder(), cfg->local, fo, StderrProgress());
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

void AddMemoryImportCommand(CLI::App& memory_app, std::shared_ptr<const MemoryOptions> options,
                            int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = memory_app.add_subcommand(
      "import",
      "Import a labelled walk (data.json + images/) into LTM as confirmed events (site calibration); "
      "the memory is `locomem memory`'s --db PATH or --target HOST:PORT, before or after `import`");
  // --db, --target, --index, --timeout and the link flags are the group's.
  cmd->fallthrough();
  cmd->add_option("--data", args->data, "Directory with data.json and images/<id>.jpg")->required();
  cmd->add_option("--namespace", args->ns, "LTM namespace (site)")->capture_default_str();
  cmd->add_option("--limit", args->limit, "Import only the first N events (0 = all)");
  cmd->add_option("--timeout-ms", args->timeout_ms,
                  "Per-call timeout with --target in ms (default: --timeout)");
  cmd->add_option("--config", args->config,
                  "agent YAML (the mapping under a service's `agent:` key): embedders, local backend");
  cmd->add_flag("--no-fit", args->no_fit, "Import the events only; do not fit and store the fusion model");
  cmd->callback([args, options, &exit_code, &env] {
    MemoryOptions memory_options = *options;
    if (args->timeout_ms) memory_options.timeout_seconds = *args->timeout_ms / 1000.0;
    exit_code = RunImport(*args, memory_options, env);
  });
}

}  // namespace locomem::cli
