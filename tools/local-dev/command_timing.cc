// Dev tool: the command model alone on a labelled walk's commands — its top
// mode against the label per command type, and what reading a command costs
// (thread CPU time; run under `taskset -c 1` for stable figures): the
// model's construction (opening WordNet, resolving the seeds), the first
// pass over the commands (every distinct word looked up in WordNet) and
// later passes (every word cached). Reads the dataset at run time; nothing
// derived from it is stored.
//
//   locomem_command_timing DATASET_DIR [--no-wordnet] [--passes N] [--off RULE ...] [--misses]
//
// --off switches a reading rule of LocalRules off (ablation); --misses
// prints the commands whose top mode is not the label.
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command_model.h"

using namespace locomem;
using namespace locomem::agent::local;

namespace {

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
}

struct Item {
  std::string command, type;
  Mode mode;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DATASET_DIR [--no-wordnet] [--passes N] [--off RULE ...] [--misses]\n",
                 argv[0]);
    return 2;
  }
  CommandLexicon::Options opts;
  int passes = 20;
  LocalRules rules;
  bool misses = false;
  for (int a = 2; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--off" && a + 1 < argc) {
      const std::string name = argv[++a];
      bool found = false;
      for (const auto& sw : LocalRuleSwitches()) {
        if (sw.name == name) {
          rules.*sw.field = false;
          found = true;
        }
      }
      if (!found) {
        std::fprintf(stderr, "unknown rule %s\n", name.c_str());
        return 2;
      }
    } else if (s == "--misses") {
      misses = true;
    } else if (s == "--no-wordnet") {
      opts.wordnet.use_wordnet = false;
    } else if (s == "--passes" && a + 1 < argc) {
      passes = std::max(2, std::atoi(argv[++a]));
    } else {
      std::fprintf(stderr, "unknown argument %s\n", s.c_str());
      return 2;
    }
  }
  std::ifstream in(std::string(argv[1]) + "/data.json");
  if (!in) {
    std::fprintf(stderr, "cannot read %s/data.json\n", argv[1]);
    return 1;
  }
  std::vector<Item> items;
  for (const auto& e : nlohmann::json::parse(in)) {
    const auto mode = ModeFromName(e.at("locomotion_mode").get<std::string>());
    if (!mode) continue;
    items.push_back({e.at("command").get<std::string>(), e.at("command_type").get<std::string>(), *mode});
  }
  if (items.empty()) {
    std::fprintf(stderr, "no labelled commands\n");
    return 1;
  }

  const double t0 = ThreadCpuMs();
  const CommandModel model(opts, rules);
  const double t1 = ThreadCpuMs();
  std::map<std::string, std::pair<int, int>> by_type;  // type -> (right, total)
  for (const Item& it : items) {
    const CommandEvidence ev = model.Understand(it.command);
    auto& [right, total] = by_type[it.type];
    const Mode top = ModeAt(ArgMax(ev.probabilities));
    right += top == it.mode ? 1 : 0;
    if (misses && top != it.mode) {
      std::printf("miss %-16s %s -> %s: %s\n", it.type.c_str(),
                  std::string(ModeAbbreviation(it.mode)).c_str(), std::string(ModeAbbreviation(top)).c_str(),
                  it.command.c_str());
    }
    ++total;
  }
  const double t2 = ThreadCpuMs();
  for (int p = 1; p < passes; ++p) {
    for (const Item& it : items) (void)model.Understand(it.command);
  }
  const double t3 = ThreadCpuMs();

  const double n = static_cast<double>(items.size());
  std::printf("wordnet %s (%zu seeds resolved), %zu commands, %zu distinct words looked up\n",
              model.lexicon().wordnet().available() ? "open" : "not used",
              model.lexicon().wordnet().resolved_seeds(), items.size(), model.lexicon().wordnet().lookups());
  std::printf("construction %.2f ms; first pass %.3f ms/command; cached passes %.4f ms/command (%d passes)\n",
              t1 - t0, (t2 - t1) / n, (t3 - t2) / (n * (passes - 1)), passes - 1);
  for (const auto& [type, rt] : by_type) {
    std::printf("command top mode %-16s %d/%d = %.3f\n", type.c_str(), rt.first, rt.second,
                static_cast<double>(rt.first) / rt.second);
  }
  return 0;
}
