// Dev tool: replays a labelled walk through the real Pipeline with the local
// backend and prints the quality figures for the three memory
// conditions (cold start) and the calibrated split. Reads the dataset at run
// time; nothing derived from it is stored.
//
//   locomem_local_eval DATASET_DIR [--split N] [--per-event] [--no-guard] [--folds K [--forward]]
//                      [--place-knn K] [--timing] [--features] [--only LABEL]
//                      [--set key=value ...]   (LocalBackendConfig fields)
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "eval_support.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/place_descriptor.h"
#include "locomem/frame_set.h"
#include "visual_features.h"

using namespace locomem;

namespace {

bool SetField(agent::local::LocalBackendConfig& c, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (k.rfind("rules.", 0) == 0) {
    for (const auto& sw : agent::local::LocalRuleSwitches()) {
      if (k.substr(6) != sw.name) continue;
      c.rules.*sw.field = v != 0.0;
      return true;
    }
    return false;
  }
  if (k == "ltm_labelled_vote")
    c.ltm_labelled_vote = v;
  else if (k == "ltm_unlabelled_vote")
    c.ltm_unlabelled_vote = v;
  else if (k == "ltm_self_labelled_vote")
    c.ltm_self_labelled_vote = v;
  else if (k == "place_floor")
    c.place_floor = v;
  else if (k == "place_span")
    c.place_span = v;
  else if (k == "place_kernel")
    c.place_kernel = v;
  else if (k == "place_voters")
    c.place_voters = static_cast<int>(v);
  else if (k == "ltm_min_similarity")
    c.ltm_min_similarity = v;
  else if (k == "ltm_text_floor")
    c.ltm_text_floor = v;
  else if (k == "ltm_image_floor")
    c.ltm_image_floor = v;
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
    std::printf("%3zu %s %-5s pred=%-5s conf=%.2f v=%.2f d=%.2f %s%s %-5s %s\n", i,
                r.truth == r.predicted ? "  " : "XX", std::string(ModeAbbreviation(r.truth)).c_str(),
                std::string(ModeAbbreviation(r.predicted)).c_str(), r.confidence, r.vagueness, r.discrepancy,
                r.refined ? "R" : " ",
                r.label_source == LabelSource::kSelfLabelled    ? "S"
                : r.label_source == LabelSource::kGuardOverride ? "G"
                                                                : " ",
                r.command_type.substr(0, 5).c_str(), r.command.c_str());
    if (g_cot && r.truth != r.predicted) {
      std::printf("%s\n   hits:", r.chain_of_thought.c_str());
      for (const auto& [t, im] : r.hit_similarities) std::printf(" (%.2f,%.2f)", t, im);
      std::printf("\n");
    }
  }
}

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Prints the raw visual measurements of every event as CSV (to study which
/// cues separate which modes; nothing is stored).
int Features(const std::string& dir, const agent::local::LocalBackendConfig& cfg) {
  auto walk = agent::local::LoadLabelledWalk(dir);
  if (!walk.ok()) {
    std::cerr << walk.status().ToString() << "\n";
    return 1;
  }
  std::printf(
      "i,mode,type,vmotion,tracked,upper_dark,hazard_up,hazard,warm,obstacle_frames,obstacle_area,command\n");
  int i = 0;
  for (const auto& le : *walk) {
    auto frames = agent::DecodeGrid(ReadFileBytes(le.image_path));
    if (!frames.ok()) return 1;
    const auto f = agent::local::AnalyseFrames(*frames, cfg.analysis_side);
    std::printf("%d,%s,%s,%.3f,%.2f,%.3f,%.4f,%.4f,%.4f,%d,%.4f,\"%s\"\n", i++,
                std::string(ModeAbbreviation(le.mode)).c_str(), le.command_type.substr(0, 5).c_str(),
                f.vertical_motion, f.tracked_fraction, f.upper_dark_share, f.hazard_upper, f.hazard_any,
                f.warm_saturated, f.path_obstacle_frames, f.path_obstacle_area, le.command.c_str());
  }
  return 0;
}

/// Per-event cost of decoding the grid + local Perceive (no memory), in
/// thread CPU time so that other load on the machine does not count.
int Timing(const std::string& dir, const agent::local::LocalBackendConfig& cfg) {
  auto walk = agent::local::LoadLabelledWalk(dir);
  if (!walk.ok()) {
    std::cerr << walk.status().ToString() << "\n";
    return 1;
  }
  // One core: OpenCV's worker threads would otherwise hide work from the
  // thread CPU clock.
  cv::setNumThreads(1);
  auto backend = agent::local::MakeLocalBackend(cfg);
  std::vector<double> decode, perceive, total;
  for (int rep = 0; rep < 2; ++rep) {
    for (const auto& le : *walk) {
      const std::string bytes = ReadFileBytes(le.image_path);
      const double t0 = ThreadCpuMs();
      auto frames = agent::DecodeGrid(bytes);
      const double t1 = ThreadCpuMs();
      if (!frames.ok()) return 1;
      agent::Event ev;
      ev.session_id = "t";
      ev.command = le.command;
      ev.frames = std::move(frames).value();
      auto out = backend->Perceive(ev, {});
      const double t2 = ThreadCpuMs();
      if (!out.ok()) return 1;
      if (rep == 0) continue;  // warm-up pass
      decode.push_back(t1 - t0);
      perceive.push_back(t2 - t1);
      total.push_back(t2 - t0);
    }
  }
  auto report = [](const char* name, std::vector<double> v) {
    std::sort(v.begin(), v.end());
    double mean = 0;
    for (double x : v) mean += x;
    mean /= v.size();
    std::printf("%-9s mean=%.2fms median=%.2fms p95=%.2fms max=%.2fms (thread CPU, n=%zu)\n", name, mean,
                v[v.size() / 2], v[v.size() * 95 / 100], v.back(), v.size());
  };
  report("decode", decode);
  report("perceive", perceive);
  report("total", total);
  return 0;
}

/// The place descriptor alone: each event labelled by the k nearest
/// remembered events (set similarity of the frame sets, votes weighted by
/// similarity), with the first `split` events as memory for the rest, and in
/// a 4-fold time-ordered cross-validation (memory = the other blocks). Also
/// the pooled vector's cosine alone, for comparison.
int PlaceKnn(const std::string& dir, std::size_t split, int k) {
  auto walk = agent::local::LoadLabelledWalk(dir);
  if (!walk.ok()) {
    std::cerr << walk.status().ToString() << "\n";
    return 1;
  }
  std::vector<std::vector<float>> sets, pooled;
  for (const auto& le : *walk) {
    auto frames = agent::DecodeGrid(ReadFileBytes(le.image_path));
    if (!frames.ok()) return 1;
    sets.push_back(agent::DescribeFrameSet(*frames));
    pooled.push_back(agent::PoolFrameSet(sets.back()));
  }
  const std::size_t n = sets.size();
  auto label = [&](std::size_t i, auto in_memory, bool use_set) {
    std::vector<std::pair<double, std::size_t>> sims;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || !in_memory(j)) continue;
      double s = 0.0;
      if (use_set) {
        s = FrameSetSimilarity(sets[i], sets[j]);
      } else {
        for (std::size_t d = 0; d < pooled[i].size(); ++d) s += pooled[i][d] * pooled[j][d];
      }
      sims.emplace_back(s, j);
    }
    std::sort(sims.rbegin(), sims.rend());
    std::array<double, kModeCount> votes{};
    for (std::size_t r = 0; r < sims.size() && r < static_cast<std::size_t>(k); ++r) {
      votes[static_cast<std::size_t>(ModeIndex((*walk)[sims[r].second].mode))] += sims[r].first;
    }
    return ModeAt(static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin()));
  };
  for (bool use_set : {true, false}) {
    std::size_t right = 0, sc = 0, sc_right = 0;
    for (std::size_t i = split; i < n; ++i) {
      const bool ok = label(
                          i, [&](std::size_t j) { return j < split; }, use_set) == (*walk)[i].mode;
      right += ok;
      if ((*walk)[i].command_type == "Safety-Critical") {
        ++sc;
        sc_right += ok;
      }
    }
    std::vector<double> fold_acc;
    for (int f = 0; f < 4; ++f) {
      const std::size_t a = n * static_cast<std::size_t>(f) / 4, b = n * static_cast<std::size_t>(f + 1) / 4;
      std::size_t ok = 0;
      for (std::size_t i = a; i < b; ++i) {
        ok += label(
                  i, [&](std::size_t j) { return j < a || j >= b; }, use_set) == (*walk)[i].mode;
      }
      fold_acc.push_back(static_cast<double>(ok) / static_cast<double>(b - a));
    }
    double mean = 0, sd = 0;
    for (double v : fold_acc) mean += v / 4.0;
    for (double v : fold_acc) sd += (v - mean) * (v - mean) / 4.0;
    std::printf(
        "%s k=%d: first %zu as memory -> last %zu acc=%.3f, safety-critical %zu/%zu; 4-fold CV acc=%.3f "
        "sd=%.3f\n",
        use_set ? "set similarity" : "pooled cosine ", k, split, n - split,
        static_cast<double>(right) / static_cast<double>(n - split), sc_right, sc, mean, std::sqrt(sd));
  }
  return 0;
}

/// Time-ordered cross-validation: K blocks of consecutive events; each block
/// replayed cold (a fresh session, empty memory) under each condition, and
/// under STM+LTM after the other blocks (or, forward, the earlier blocks)
/// were imported as labelled walks. Prints per-fold figures and the pooled
/// figure (all held-out predictions together).
int Folds(const std::string& dir, int k, bool forward, bool guard,
          const agent::local::LocalBackendConfig& cfg, bool per_event) {
  auto walk = agent::local::LoadLabelledWalk(dir);
  if (!walk.ok()) {
    std::cerr << walk.status().ToString() << "\n";
    return 1;
  }
  const std::size_t n = walk->size();
  struct Run {
    const char* label;
    agent::Condition cond;
    bool calibrated;
  };
  const Run runs[] = {{"cold nomem   ", agent::Condition::kNoMem, false},
                      {"cold stm     ", agent::Condition::kStmOnly, false},
                      {"cold stm+ltm ", agent::Condition::kStmLtm, false},
                      {"calib stm+ltm", agent::Condition::kStmLtm, true}};
  for (const Run& run : runs) {
    if (!g_only.empty() && std::string(run.label).find(g_only) == std::string::npos) continue;
    std::vector<local_eval::EvalRecord> pooled;
    std::vector<double> f1s;
    for (int f = 0; f < k; ++f) {
      const std::size_t a = n * static_cast<std::size_t>(f) / static_cast<std::size_t>(k);
      const std::size_t b = n * static_cast<std::size_t>(f + 1) / static_cast<std::size_t>(k);
      if (run.calibrated && forward && f == 0) continue;
      local_eval::RunOptions o;
      o.condition = run.cond;
      o.guard = guard;
      o.backend = cfg;
      o.replay_range = std::make_pair(a, b);
      o.calibrate_all_but = run.calibrated && !forward;
      o.calibrate_before = run.calibrated && forward;
      auto recs = local_eval::RunWalk(dir, o);
      if (!recs.ok()) {
        std::cerr << run.label << ": " << recs.status().ToString() << "\n";
        return 1;
      }
      if (per_event) PrintEvents(*recs);
      const auto m = local_eval::ComputeMetrics(*recs);
      f1s.push_back(m.f1);
      std::printf("%s fold %d [%zu,%zu) %s\n", run.label, f + 1, a, b, local_eval::FormatMetrics(m).c_str());
      pooled.insert(pooled.end(), recs->begin(), recs->end());
    }
    double mean = 0, sd = 0;
    for (double v : f1s) mean += v;
    mean /= static_cast<double>(f1s.size());
    for (double v : f1s) sd += (v - mean) * (v - mean);
    sd = std::sqrt(sd / static_cast<double>(f1s.size()));
    std::printf("%s POOLED fold-F1 mean=%.3f sd=%.3f | %s\n", run.label, mean, sd,
                local_eval::FormatMetrics(local_eval::ComputeMetrics(pooled)).c_str());
  }
  return 0;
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
  bool per_event = false, guard = true, forward = false;
  int folds = 0, place_k = 0;
  agent::local::LocalBackendConfig cfg;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--split" && i + 1 < argc)
      split = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--per-event")
      per_event = true;
    else if (a == "--no-guard")
      guard = false;
    else if (a == "--folds" && i + 1 < argc)
      folds = std::atoi(argv[++i]);
    else if (a == "--place-knn" && i + 1 < argc)
      place_k = std::atoi(argv[++i]);
    else if (a == "--forward")
      forward = true;
    else if (a == "--timing")
      return Timing(dir, cfg);
    else if (a == "--features")
      return Features(dir, cfg);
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
  if (place_k >= 1) return PlaceKnn(dir, split, place_k);
  if (folds >= 2) return Folds(dir, folds, forward, guard, cfg, per_event);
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
