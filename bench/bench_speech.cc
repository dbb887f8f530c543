// Recognition time of the embedded recogniser (PocketSphinx with the domain
// model, docs/SPEECH.md) on 2-3 s utterances, one decoder on one thread.
//
// The utterances are the project's own commands (not a recording's) rendered
// by flite into a temporary directory at start; the benchmark skips with a
// message when flite/sox or the pocketsphinx-en-us models are missing. The
// p50/p90/p99 counters are thread CPU time per utterance (decoding the WAV
// and recognising it), robust on a shared machine; wall time is in Google
// Benchmark's columns. LOCOMEM_BENCH_DECODER_OPTIONS sets
// speech.pocketsphinx.decoder_options for a comparison.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.h"
#include "locomem/agent/speech/audio.h"
#include "locomem/agent/speech/pocketsphinx_recognizer.h"
#include "locomem/synth/speech.h"

namespace locomem {
namespace {

namespace speech = agent::speech;

// Site commands of 2-3 s as flite speaks them (4-8 words).
const char* const kCommands[] = {
    "I'm climbing down the vertical ladder.",
    "Going up the construction ladder now.",
    "I'm walking over to the scaffold.",
    "Stepping over the pipe on the floor.",
    "Crawling under the low beam over there.",
    "I'm going to sit down for a minute.",
    "Standing up and getting back to work.",
    "Heading down the stairs to the basement.",
    "Stepping over this box in front of me.",
    "Walking forward to the next column.",
    "Climbing up the vertical ladder to the roof.",
    "Taking the stairs up to the next floor.",
};

struct SpeechFixture {
  std::string skip;  // why the benchmark cannot run, empty when it can
  std::shared_ptr<speech::SpeechRecognizer> recognizer;
  std::vector<speech::Audio> utterances;
  double mean_seconds = 0.0;
};

SpeechFixture MakeFixture() {
  SpeechFixture f;
  if (!synth::SpeechToolsAvailable()) {
    f.skip = "flite or sox is not installed: nothing to render";
    return f;
  }
  speech::PocketSphinxConfig cfg;
  // Decoder flags to compare against the defaults (docs/SPEECH.md).
  if (const char* o = std::getenv("LOCOMEM_BENCH_DECODER_OPTIONS")) cfg.decoder_options = o;
  if (Status s = speech::ValidatePocketSphinxConfig(cfg); !s.ok()) {
    f.skip = s.ToString();
    return f;
  }
  const std::vector<std::string> voices = {"slt", "rms", "awb"};
  double total = 0.0;
  for (std::size_t i = 0; i < std::size(kCommands); ++i) {
    synth::SpeechOptions o;
    o.voice = voices[i % voices.size()];
    auto wav = synth::RenderSpeech(kCommands[i], o);
    if (!wav.ok()) {
      f.skip = wav.status().ToString();
      return f;
    }
    auto audio = speech::DecodeAudio(*wav, {});
    if (!audio.ok()) {
      f.skip = audio.status().ToString();
      return f;
    }
    // Keep the 2-3 s utterances the latency target is stated for.
    if (audio->seconds() < 2.0 || audio->seconds() > 3.0) continue;
    total += audio->seconds();
    f.utterances.push_back(std::move(audio).value());
  }
  if (f.utterances.empty()) {
    f.skip = "no rendered command lasts 2-3 s";
    return f;
  }
  f.mean_seconds = total / static_cast<double>(f.utterances.size());
  auto made = speech::MakePocketSphinxRecognizer(cfg);
  if (!made.ok()) {
    f.skip = made.status().ToString();
    return f;
  }
  f.recognizer = std::move(made).value();
  return f;
}

SpeechFixture& Fixture() {
  static SpeechFixture f = MakeFixture();
  return f;
}

void BM_Recognize(benchmark::State& state) {
  SpeechFixture& f = Fixture();
  if (!f.skip.empty()) {
    state.SkipWithError(f.skip.c_str());
    return;
  }
  loadgen::Histogram us;
  std::size_t i = 0;
  int failures = 0;
  for (auto _ : state) {
    const speech::Audio& audio = f.utterances[i++ % f.utterances.size()];
    const auto t = bench::ThreadCpuMicros();
    auto heard = f.recognizer->Transcribe(audio, {});
    us.Record(bench::ThreadCpuMicros() - t);
    failures += heard.ok() ? 0 : 1;
    benchmark::DoNotOptimize(heard.ok());
  }
  bench::SetLatencyCounters(state, us);
  state.counters["utterances"] = static_cast<double>(f.utterances.size());
  state.counters["audio_s"] = f.mean_seconds;
  state.counters["failures"] = failures;
}
// Enough iterations for a p99 over every utterance several times.
BENCHMARK(BM_Recognize)->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace
}  // namespace locomem

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
