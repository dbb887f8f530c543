// Short-term memory: append and context read, with 200 worker sessions of
// one event every 2 s (the service target's load), 45 s retention.
#include "bench_support.h"
#include "locomem/memory/stm.h"

namespace {

using namespace locomem;

StmEntry Entry(double t) {
  StmEntry e;
  e.event_id = "e";
  e.timestamp = t;
  e.mode = Mode::kLevelGround;
  e.command = "I'm walking.";
  e.environment = "construction";
  e.primary_object = "floor";
  e.short_summary = "walking on level ground";
  return e;
}

constexpr int kSessions = 200;

void BM_StmAppend(benchmark::State& state) {
  memory::ShortTermMemory stm;
  std::vector<std::string> ids;
  for (int s = 0; s < kSessions; ++s) ids.push_back("session-" + std::to_string(s));
  std::int64_t n = 0;
  for (auto _ : state) {
    const double t = 2.0 * static_cast<double>(n / kSessions);
    auto r = stm.Append(ids[static_cast<std::size_t>(n % kSessions)], Entry(t));
    benchmark::DoNotOptimize(r.ok());
    ++n;
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_StmAppend);

void BM_StmContext(benchmark::State& state) {
  memory::ShortTermMemory stm;
  std::vector<std::string> ids;
  for (int s = 0; s < kSessions; ++s) ids.push_back("session-" + std::to_string(s));
  // 23 entries per session inside the 45 s window.
  for (int k = 0; k < 23; ++k)
    for (const auto& id : ids) (void)stm.Append(id, Entry(2.0 * k));
  std::int64_t n = 0;
  for (auto _ : state) {
    auto ctx = stm.Context(ids[static_cast<std::size_t>(n % kSessions)], std::nullopt);
    benchmark::DoNotOptimize(ctx.lines.size());
    ++n;
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_StmContext);

}  // namespace

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
