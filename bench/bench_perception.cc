// The local perception backend per event (command lexicon + OpenCV visual
// cues + STM prior), its refinement with five LTM hits, and the two local
// embedders the STM+LTM pipeline runs on every event.
#include "bench_support.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/event.h"
#include "locomem/agent/local/local_backend.h"

namespace {

using namespace locomem;

agent::Event MakeEvent(const bench::BenchEvent& e) {
  agent::Event ev;
  ev.session_id = "bench";
  ev.event_id = "e1";
  ev.timestamp = 100.0;
  ev.command = e.command;
  ev.frames = *agent::DecodeGrid(e.grid);
  return ev;
}

std::vector<agent::Event> Events() {
  std::vector<agent::Event> out;
  for (const auto& e : bench::SyntheticEvents(16, 3)) out.push_back(MakeEvent(e));
  return out;
}

agent::PerceptionContext StmContext() {
  agent::PerceptionContext ctx;
  for (int i = 0; i < 3; ++i) {
    StmEntry s;
    s.event_id = "p" + std::to_string(i);
    s.timestamp = 90.0 - i * 5;
    s.mode = i == 0 ? Mode::kConstructionLadderUp : Mode::kLevelGround;
    s.environment = "construction";
    s.primary_object = "ladder";
    ctx.stm.entries.push_back(s);
    ctx.stm.lines.push_back("At " + std::to_string(s.timestamp) + "s: level ground");
  }
  return ctx;
}

void BM_LocalPerceive(benchmark::State& state) {
  const auto backend = agent::local::MakeLocalBackend();
  auto events = Events();
  const agent::PerceptionContext ctx = state.range(0) != 0 ? StmContext() : agent::PerceptionContext{};
  std::size_t i = 0;
  for (auto _ : state) {
    // A new event id each time: the backend keeps the frame analysis of an
    // event for its refinement, and a repeated id would time that cache.
    agent::Event& event = events[i % events.size()];
    event.event_id = "e" + std::to_string(i++);
    auto out = backend->Perceive(event, ctx);
    if (!out.ok()) {
      state.SkipWithError(out.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(out->perception.mode);
  }
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LocalPerceive)->ArgName("stm")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_LocalRefine(benchmark::State& state) {
  const auto backend = agent::local::MakeLocalBackend();
  const auto events = Events();
  const agent::PerceptionContext ctx = StmContext();
  std::vector<LtmHit> hits;
  for (int h = 0; h < 5; ++h) {
    LtmHit hit;
    hit.event.mode = ModeAt(h * 2);
    hit.event.summary = "earlier event";
    hit.similarity = 0.8 - 0.1 * h;
    hit.composite = 0.7 - 0.1 * h;
    hits.push_back(hit);
  }
  const auto initial = backend->Perceive(events[0], ctx)->perception;
  std::size_t i = 0;
  for (auto _ : state) {
    auto out = backend->Refine(events[i++ % events.size()], ctx, hits, initial);
    benchmark::DoNotOptimize(out.ok());
  }
}
BENCHMARK(BM_LocalRefine)->Unit(benchmark::kMillisecond);

void BM_TextEmbed(benchmark::State& state) {
  agent::HashedTextEmbedder embedder;
  for (auto _ : state) benchmark::DoNotOptimize(embedder.Embed("I'm going to climb down the ladder now."));
}
BENCHMARK(BM_TextEmbed)->Unit(benchmark::kMicrosecond);

void BM_ImageEmbed(benchmark::State& state) {
  agent::ImageDescriptorEmbedder embedder;
  const auto events = Events();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(embedder.Embed(events[i++ % events.size()].frames));
}
BENCHMARK(BM_ImageEmbed)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
