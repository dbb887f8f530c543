// `locomem memory fit`: fits the local backend's fusion model on a labelled
// walk without storing anything, prints the weights and the out-of-fold
// figures, and optionally writes the model as JSON (for the config key
// `agent.local.fusion_model_file`). `--cold` fits the way the built-in cold
// default was fitted (no frame classifier).
//
//   locomem memory fit --data DIR [--config FILE] [--out FILE] [--cold] [--folds K] [--l2 X] [--prior FILE]
//
// Registered by the `memory` subcommand (cmd_memory.cc).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "agent_config_file.h"
#include "commands.h"
#include "fit_support.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/fusion_fit.h"
#include "locomem/memory/embedded_memory.h"

namespace locomem::cli {
namespace {

struct FitArgs {
  std::string data;
  std::string config;
  std::string out;
  std::string prior;
  bool cold = false;
  int folds = 5;
  double l2 = 2.0;
};

Result<std::shared_ptr<const agent::local::FusionModel>> ReadPrior(const std::string& path) {
  if (path.empty()) return std::shared_ptr<const agent::local::FusionModel>();
  std::ifstream in(path);
  if (!in) return NotFound("cannot open --prior " + path);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  auto model = agent::local::FusionModel::FromJson(text);
  if (!model.ok()) return model.status().WithContext("--prior " + path);
  return std::make_shared<const agent::local::FusionModel>(std::move(model).value());
}

}  // namespace

/// Prints fit progress on stderr, one line per fold.
agent::local::FitProgress StderrProgress() {
  return [](int done, int total, const std::string& what) {
    std::cerr << "fit: " << what << " " << done << "/" << total << "\n";
  };
}

namespace {

int RunFit(const FitArgs& a, const config::Environment& env) {
  auto cfg = LoadAgentConfigFile(a.config, env);
  if (!cfg.ok()) {
    std::cerr << "locomem memory fit: " << cfg.status().ToString() << "\n";
    return 2;
  }
  auto prior = ReadPrior(a.prior);
  if (!prior.ok()) {
    std::cerr << "locomem memory fit: " << prior.status().ToString() << "\n";
    return 2;
  }
  auto te = agent::MakeTextEmbedder(cfg->embedder);
  auto ie = agent::MakeImageEmbedder(cfg->embedder);
  if (!te.ok() || !ie.ok()) {
    std::cerr << "locomem memory fit: " << (te.ok() ? ie.status() : te.status()).ToString() << "\n";
    return 1;
  }
  agent::local::FusionFitOptions fo;
  fo.folds = a.folds;
  fo.l2 = a.l2;
  fo.prior = *prior;
  fo.fit_frame_classifier = !a.cold;
  fo.place_top_k = cfg->pipeline.place_top_k;
  fo.ltm_top_k = cfg->pipeline.ltm_top_k;
  fo.id = a.cold ? "cold-fitted" : "fitted";
  fo.description = "fitted on " + a.data + (a.cold ? " without a frame classifier" : "");
  auto model = agent::local::FitFusionModel(a.data, &memory::EmbeddedMemory::OpenScratch, **te, **ie,
                                            cfg->local, fo, StderrProgress());
  if (!model.ok()) {
    std::cerr << "locomem memory fit: " << model.status().ToString() << "\n";
    const auto code = model.status().code();
    return code == StatusCode::kInvalidArgument || code == StatusCode::kNotFound ? 2 : 1;
  }
  std::cout << agent::local::FitReportText(*model);
  if (!a.out.empty()) {
    std::ofstream out(a.out, std::ios::binary | std::ios::trunc);
    out << model->ToJson() << "\n";
    if (!out) {
      std::cerr << "locomem memory fit: cannot write " << a.out << "\n";
      return 1;
    }
    std::cout << "wrote " << a.out << "\n";
  }
  return 0;
}

}  // namespace

void AddMemoryFitCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd =
      memory_app.add_subcommand("fit",
                                "Fit the local backend's fusion model on a labelled walk (data.json + "
                                "images/) and print its weights and "
                                "out-of-fold figures; nothing is stored (`memory import` fits and stores)");
  cmd->add_option("--data", args->data, "Directory with data.json and images/<id>.jpg")->required();
  cmd->add_option("--config", args->config, "agent YAML (the mapping under a service's `agent:` key)");
  cmd->add_option("--out", args->out, "Write the model as JSON (agent.local.fusion_model_file)");
  cmd->add_option("--prior", args->prior,
                  "Model JSON whose weights the fit is pulled towards (default: all 1)");
  cmd->add_flag("--cold", args->cold, "Fit as the built-in cold default was fitted: no frame classifier");
  cmd->add_option("--folds", args->folds, "Contiguous blocks of the walk for the out-of-fold fit")
      ->check(CLI::Range(2, 50))
      ->capture_default_str();
  cmd->add_option("--l2", args->l2, "Pull of the weights towards the prior's")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->callback([args, &exit_code, &env] { exit_code = RunFit(*args, env); });
}

}  // namespace locomem::cli
