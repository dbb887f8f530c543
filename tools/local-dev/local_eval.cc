// Dev tool: replays a labelled walk through the real Pipeline with the local
// backend and prints the quality figures of issue 4 for the three memory
// conditions (cold start) and the calibrated split. Reads the dataset at run
// time; nothing derived from it is stored.
//
//   locomem_local_eval DATASET_DIR [--split N] [--per-event] [--no-guard]
//                      [--set key=value ...]   (LocalBackendConfig fields)
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "eval_support.h"

using namespace locomem;

namespace {

bool SetField(agent::local::LocalBackendConfig& c, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (k == "command_weight")
    c.command_weight = v;
  else if (k == "visual_weight")
    c.visual_weight = v;
  else if (k == "stm_weight")
    c.stm_weight = v;
  else if (k == "ltm_weight")
    c.ltm_weight = v;
  else if (k == "ltm_labelled_vote")
    c.ltm_labelled_vote = v;
  else if (k == "ltm_unlabelled_vote")
    c.ltm_unlabelled_vote = v;
  else if (k == "ltm_min_similarity")
    c.ltm_min_similarity = v;
  else if (k == "vagueness_discount")
    c.vagueness_discount = v;
  else if (k == "ltm_text_floor")
    c.ltm_text_floor = v;
  else if (k == "ltm_image_floor")
    c.ltm_image_floor = v;
  else if (k == "temperature")
    c.temperature = v;
  else if (k == "source_floor")
    c.source_floor = v;
  else if (k == "analysis_side")
    c.analysis_side = static_cast<int>(v);
  else if (k == "use_visual")
    c.use_visual = v != 0.0;
  else
    return false;
  return true;
}

bool g_cot = false;
std::string g_only;  // run only the conditions whose label contains this

void PrintEvents(const std::vector<local_eval::EvalRecord>& recs) {
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const auto& r = recs[i];
    std::printf("%3zu %s %-5s pred=%-5s conf=%.2f v=%.2f d=%.2f %s %-5s %s\n", i,
                r.truth == r.predicted ? "  " : "XX", std::string(ModeAbbreviation(r.truth)).c_str(),
                std::string(ModeAbbreviation(r.predicted)).c_str(), r.confidence, r.vagueness, r.discrepancy,
                r.refined ? "R" : " ", r.command_type.substr(0, 5).c_str(), r.command.c_str());
    if (g_cot && r.truth != r.predicted) {
      std::printf("%s\n   hits:", r.chain_of_thought.c_str());
      for (const auto& [t, im] : r.hit_similarities) std::printf(" (%.2f,%.2f)", t, im);
      std::printf("\n");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr
        << "usage: locomem_local_eval DATASET_DIR [--split N] [--per-event] [--no-guard] [--set k=v]...\n";
    return 2;
  }
  const std::string dir = argv[1];
  std::size_t split = 56;
  bool per_event = false, guard = true;
  agent::local::LocalBackendConfig cfg;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--split" && i + 1 < argc)
      split = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--per-event")
      per_event = true;
    else if (a == "--no-guard")
      guard = false;
    else if (a == "--cot")
      g_cot = per_event = true;
    else if (a == "--only" && i + 1 < argc)
      g_only = argv[++i];
    else if (a == "--set" && i + 1 < argc && SetField(cfg, argv[i + 1]))
      ++i;
    else {
      std::cerr << "unknown argument: " << a << "\n";
      return 2;
    }
  }
  struct Run {
    const char* label;
    agent::Condition cond;
    bool calibrated;
  };
  for (const Run& run : {Run{"cold nomem   ", agent::Condition::kNoMem, false},
                         Run{"cold stm     ", agent::Condition::kStmOnly, false},
                         Run{"cold stm+ltm ", agent::Condition::kStmLtm, false},
                         Run{"calib nomem  ", agent::Condition::kNoMem, true},
                         Run{"calib stm    ", agent::Condition::kStmOnly, true},
                         Run{"calib stm+ltm", agent::Condition::kStmLtm, true}}) {
    if (!g_only.empty() && std::string(run.label).find(g_only) == std::string::npos) continue;
    local_eval::RunOptions o;
    o.condition = run.cond;
    o.guard = guard;
    o.backend = cfg;
    if (run.calibrated) o.calibrate_first = split;
    auto recs = local_eval::RunWalk(dir, o);
    if (!recs.ok()) {
      std::cerr << run.label << ": " << recs.status().ToString() << "\n";
      return 1;
    }
    if (per_event) PrintEvents(*recs);
    std::printf("%s %s\n", run.label, local_eval::FormatMetrics(local_eval::ComputeMetrics(*recs)).c_str());
  }
  return 0;
}
