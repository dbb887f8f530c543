// The whole in-process pipeline per event, on one thread: decode the grid,
// then agent::Agent::Predict (the facade the service calls) with the default
// agent config - the local backend and embedders - over EmbeddedMemory
// (STM + durable LTM on a temp SQLite file). Before timing, every distinct
// event runs once in its own session, so that the caches a running service
// has filled (the WordNet lookups of the command words, the descriptor's
// first allocation) are filled here too. Counters give the
// mean milliseconds of every pipeline stage, so the split of the per-event
// cost is visible next to the total. Pipeline/FullImdecode decodes the same
// grids at full size (cv::imdecode), the reference the per-event cost is
// compared with, in the same process and machine state. With record=1 every
// event also writes its decision record (docs/DECISIONS.md) the way the
// service does: the grid's SHA-256, then the record in the event's LTM
// transaction (or alone for NoMem/STMOnly).
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "bench_support.h"
#include "locomem/agent/agent.h"
#include "locomem/digest.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/embedded_memory.h"

namespace {

using namespace locomem;

/// Removes the directory when it goes out of scope: declared before the store
/// and the pipeline, it runs after both are gone (the HNSW graphs are saved at
/// close, so removing the directory earlier left them behind).
struct RemovedAtExit {
  std::filesystem::path dir;
  ~RemovedAtExit() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

void BM_PipelineEvent(benchmark::State& state) {
  const auto condition = static_cast<agent::Condition>(state.range(0));
  const bool decode_each = state.range(1) != 0;
  const auto dir = bench::FreshTempDir("pipeline");
  const RemovedAtExit cleanup{dir};
  memory::EmbeddedMemoryConfig mcfg;
  mcfg.db_path = (dir / "ltm.db").string();
  mcfg.ltm.index = state.range(2) != 0 ? memory::IndexKind::kHnsw : memory::IndexKind::kExact;
  auto mem = memory::EmbeddedMemory::Open(mcfg);
  if (!mem.ok()) {
    state.SkipWithError(mem.status().ToString().c_str());
    return;
  }
  std::shared_ptr<memory::EmbeddedMemory> embedded = std::move(*mem);
  std::shared_ptr<memory::MemoryBackend> memory = embedded;
  const bool record = state.range(3) != 0;
  agent::PredictOptions opts;
  opts.request.condition = condition;
  if (record) opts.request.decisions = memory::MakeLtmDecisionRecorder(embedded->ltm());
  const agent::AgentConfig agent_config;
  agent::AgentOptions agent_options;
  agent_options.memory = memory;
  auto built = agent::Agent::Create(agent_config, std::move(agent_options));
  if (!built.ok()) {
    state.SkipWithError(built.status().ToString().c_str());
    return;
  }
  agent::Agent& agent = **built;
  const auto events = bench::SyntheticEvents(32, 5);
  std::vector<agent::Frames> decoded;
  for (const auto& e : events) decoded.push_back(*agent::DecodeGrid(e.grid));
  for (std::size_t i = 0; i < events.size(); ++i) {
    agent::Event warm;
    warm.session_id = "warm-up-" + std::to_string(i);
    warm.timestamp = 1.0;
    warm.command = events[i].command;
    warm.frames = decoded[i];
    if (auto r = agent.Predict(std::move(warm), opts); !r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
  }

  constexpr int kSessions = 8;
  std::map<std::string, double> stage_ms;
  std::int64_t refined = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const std::size_t i = static_cast<std::size_t>(n) % events.size();
    agent::Event ev;
    ev.session_id = "s" + std::to_string(n % kSessions);
    ev.timestamp = 1000.0 + 2.0 * static_cast<double>(n / kSessions);
    ev.command = events[i].command;
    if (decode_each) {
      auto frames = agent::DecodeGrid(events[i].grid);
      if (!frames.ok()) {
        state.SkipWithError(frames.status().ToString().c_str());
        break;
      }
      ev.frames = std::move(*frames);
    } else {
      ev.frames = decoded[i];
    }
    if (record) {
      opts.request.decision_context.received_at = 1.7e9 + static_cast<double>(n);
      opts.request.decision_context.grid_sha256 = Sha256Hex(events[i].grid);
    }
    auto answer = agent.Predict(std::move(ev), opts);
    if (!answer.ok()) {
      state.SkipWithError(answer.status().ToString().c_str());
      break;
    }
    for (const auto& t : answer->result.timings) stage_ms[t.stage] += t.ms;
    refined += answer->result.refined ? 1 : 0;
    ++n;
  }
  state.counters["events_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
  if (n > 0) {
    for (const auto& [stage, ms] : stage_ms) state.counters[stage + "_ms"] = ms / static_cast<double>(n);
    state.counters["refined_frac"] = static_cast<double>(refined) / static_cast<double>(n);
  }
}
// Args: condition (agent::Condition value), decode the grid per event (0/1),
// HNSW LTM index (0/1), decision record per event (0/1).
void Args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"cond", "decode", "hnsw", "record"});
  b->Args({static_cast<int>(agent::Condition::kStmLtm), 1, 0, 0});
  b->Args({static_cast<int>(agent::Condition::kStmLtm), 1, 0, 1});
  b->Args({static_cast<int>(agent::Condition::kStmLtm), 0, 0, 0});
  b->Args({static_cast<int>(agent::Condition::kStmLtm), 1, 1, 0});
  b->Args({static_cast<int>(agent::Condition::kStmOnly), 1, 0, 0});
  b->Args({static_cast<int>(agent::Condition::kNoMem), 1, 0, 0});
  b->Args({static_cast<int>(agent::Condition::kNoMem), 1, 0, 1});
  b->Unit(benchmark::kMillisecond);
  b->MinTime(3.0);
}
BENCHMARK(BM_PipelineEvent)->Apply(Args);

/// The reference of the per-event cost: a full cv::imdecode of the grids the
/// pipeline benchmark decodes, in turn.
void BM_FullImdecode(benchmark::State& state) {
  const auto events = bench::SyntheticEvents(32, 5);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::string& grid = events[i++ % events.size()].grid;
    const cv::Mat bytes(1, static_cast<int>(grid.size()), CV_8U, const_cast<char*>(grid.data()));
    cv::Mat m = cv::imdecode(bytes, cv::IMREAD_COLOR);
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_FullImdecode)->Name("Pipeline/FullImdecode")->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
