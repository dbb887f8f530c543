#include "eval_support.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "locomem/agent/agent.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/memory/embedded_memory.h"

namespace locomem::local_eval {

EvalMetrics ComputeMetrics(const std::vector<EvalRecord>& records) {
  EvalMetrics m;
  m.n = records.size();
  if (records.empty()) return m;
  std::array<double, kModeCount> tp{}, fp{}, fn{}, support{};
  std::array<double, 10> bin_conf{}, bin_acc{}, bin_n{};
  std::map<std::string, std::size_t> type_correct;
  std::size_t correct = 0;
  for (const EvalRecord& r : records) {
    const int t = ModeIndex(r.truth), p = ModeIndex(r.predicted);
    support[t] += 1;
    const bool ok = t == p;
    if (ok) {
      tp[t] += 1;
      ++correct;
    } else {
      fp[p] += 1;
      fn[t] += 1;
    }
    m.brier += (r.confidence - (ok ? 1.0 : 0.0)) * (r.confidence - (ok ? 1.0 : 0.0));
    const int b = std::clamp(static_cast<int>(r.confidence * 10.0), 0, 9);
    bin_conf[b] += r.confidence;
    bin_acc[b] += ok ? 1.0 : 0.0;
    bin_n[b] += 1;
    m.type_count[r.command_type] += 1;
    type_correct[r.command_type] += ok ? 1 : 0;
    if (r.refined) ++m.refined;
    m.mean_predict_ms += r.predict_ms;
    m.mean_decode_ms += r.decode_ms;
  }
  const double n = static_cast<double>(records.size());
  m.accuracy = correct / n;
  m.brier /= n;
  for (int b = 0; b < 10; ++b) {
    if (bin_n[b] > 0) m.ece += bin_n[b] / n * std::fabs(bin_acc[b] / bin_n[b] - bin_conf[b] / bin_n[b]);
  }
  for (int i = 0; i < kModeCount; ++i) {
    if (support[i] == 0) continue;
    const double prec = tp[i] + fp[i] > 0 ? tp[i] / (tp[i] + fp[i]) : 0.0;
    const double rec = tp[i] / support[i];
    const double f1 = prec + rec > 0 ? 2 * prec * rec / (prec + rec) : 0.0;
    m.precision += support[i] / n * prec;
    m.recall += support[i] / n * rec;
    m.f1 += support[i] / n * f1;
  }
  for (const auto& [type, count] : m.type_count)
    m.type_accuracy[type] = type_correct[type] / static_cast<double>(count);
  m.mean_predict_ms /= n;
  m.mean_decode_ms /= n;
  return m;
}

std::string FormatMetrics(const EvalMetrics& m) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "n=%zu acc=%.3f P=%.3f R=%.3f F1=%.3f Brier=%.3f ECE=%.3f refined=%zu predict=%.1fms decode=%.1fms",
      m.n, m.accuracy, m.precision, m.recall, m.f1, m.brier, m.ece, m.refined, m.mean_predict_ms,
      m.mean_decode_ms);
  std::string out = buf;
  for (const auto& [type, acc] : m.type_accuracy) {
    std::snprintf(buf, sizeof buf, " | %s acc=%.3f (n=%zu)", type.c_str(), acc, m.type_count.at(type));
    out += buf;
  }
  return out;
}

Result<std::vector<EvalRecord>> RunWalk(const std::string& dir, const RunOptions& opts) {
  LOCOMEM_ASSIGN_OR_RETURN(auto walk, agent::local::LoadLabelledWalk(dir));
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = opts.db_path;
  LOCOMEM_ASSIGN_OR_RETURN(auto mem_unique, memory::EmbeddedMemory::Open(mc));
  std::shared_ptr<memory::MemoryBackend> mem(std::move(mem_unique));
  // Built as the service builds it: the default agent config with this
  // run's local backend, condition and guard.
  agent::AgentConfig ac;
  ac.local = opts.backend;
  ac.pipeline.condition = opts.condition;
  ac.pipeline.guard_enabled = opts.guard;
  agent::AgentOptions ao;
  ao.memory = mem;
  LOCOMEM_ASSIGN_OR_RETURN(auto agent, agent::Agent::Create(ac, std::move(ao)));
  auto& te = *agent->text_embedder();
  auto& ie = *agent->image_embedder();
  auto& backend = *agent->backend();
  std::size_t first = 0;
  if (opts.calibrate_first) {
    agent::local::ImportOptions io;
    io.limit = *opts.calibrate_first;
    LOCOMEM_ASSIGN_OR_RETURN(auto rep, agent::local::ImportLabelledWalk(dir, *mem, te, ie, backend, io));
    first = std::min(walk.size(), rep.imported);
  }
  std::size_t last = walk.size();
  if (opts.replay_range) {
    first = std::min(opts.replay_range->first, walk.size());
    last = std::min(std::max(opts.replay_range->second, first), walk.size());
    if (opts.calibrate_all_but || (opts.calibrate_before && first > 0)) {
      agent::local::ImportOptions io;
      if (opts.calibrate_before) {
        io.limit = first;
      } else {
        io.skip = std::make_pair(first, last);
      }
      LOCOMEM_RETURN_IF_ERROR(agent::local::ImportLabelledWalk(dir, *mem, te, ie, backend, io).status());
    }
  }
  std::vector<EvalRecord> out;
  for (std::size_t i = first; i < last; ++i) {
    const auto& le = walk[i];
    std::ifstream in(le.image_path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    const auto t0 = std::chrono::steady_clock::now();
    auto frames = agent::DecodeGrid(bytes);
    const auto t1 = std::chrono::steady_clock::now();
    if (!frames.ok()) return frames.status().WithContext(le.image_path);
    agent::Event ev;
    ev.session_id = "eval";
    ev.event_id = le.id;
    ev.timestamp = le.timestamp;
    ev.command = le.command;
    ev.frames = std::move(frames).value();
    auto answer = agent->Predict(std::move(ev), {});
    const auto t2 = std::chrono::steady_clock::now();
    if (!answer.ok()) return answer.status().WithContext("event " + le.id);
    const agent::PredictionResult* r = &answer->result;
    EvalRecord rec;
    rec.command = le.command;
    rec.command_type = le.command_type;
    rec.truth = le.mode;
    rec.predicted = r->final.mode;
    rec.confidence = r->final.scores.confidence;
    rec.vagueness = r->final.scores.vagueness;
    rec.discrepancy = r->final.scores.discrepancy;
    rec.refined = r->refined;
    rec.label_source = r->label_source;
    rec.chain_of_thought = r->final.chain_of_thought;
    for (const auto& h : r->retrieved)
      rec.hit_similarities.emplace_back(h.text_similarity, h.image_similarity);
    rec.decode_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    rec.predict_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    out.push_back(std::move(rec));
  }
  return out;
}

}  // namespace locomem::local_eval
