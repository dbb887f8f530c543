#include "bench_support.h"

#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "locomem/agent/image_threads.h"
#include "locomem/memory/decision.h"
#include "locomem/modes.h"
#include "locomem/synth/synth.h"

namespace locomem::bench {

void UseServiceImageThreads() {
  (void)agent::SetImageLibraryThreads(1);
}

int RunBenchmarks(int argc, char** argv) {
  UseServiceImageThreads();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

namespace {
std::string Encode(const cv::Mat& grid) {
  std::vector<unsigned char> out;
  cv::imencode(".jpg", grid, out, {cv::IMWRITE_JPEG_QUALITY, 88});
  return {out.begin(), out.end()};
}
}  // namespace

std::string SyntheticGrid(std::uint64_t seed) {
  return Encode(synth::TileGrid(synth::RenderFrames(Mode::kConstructionLadderUp, seed)));
}

std::vector<BenchEvent> SyntheticEvents(int count, std::uint64_t seed) {
  synth::WalkOptions opts;
  opts.events = count;
  opts.seed = seed;
  std::vector<BenchEvent> out;
  auto walk = synth::PlanWalk(opts);
  if (!walk.ok()) return out;
  for (const auto& e : *walk)
    out.push_back({e.command, Encode(synth::TileGrid(synth::RenderFrames(e.mode, e.render_seed)))});
  return out;
}

std::optional<std::string> DatasetGrid() {
  const char* env = std::getenv("LOCOMEM_DATASET");
  if (env == nullptr || *env == '\0') return std::nullopt;
  const std::filesystem::path dir = env;
  std::ifstream data(dir / "data.json");
  if (!data) return std::nullopt;
  const auto j = nlohmann::json::parse(data, nullptr, false);
  if (!j.is_array() || j.empty() || !j[0].contains("id")) return std::nullopt;
  std::ifstream img(dir / "images" / (j[0]["id"].get<std::string>() + ".jpg"), std::ios::binary);
  if (!img) return std::nullopt;
  std::ostringstream buf;
  buf << img.rdbuf();
  return buf.str();
}

std::vector<float> RandomUnit(int dim, std::mt19937_64& rng) {
  std::normal_distribution<float> n(0.0F, 1.0F);
  std::vector<float> v(static_cast<std::size_t>(dim));
  double norm = 0;
  for (float& x : v) {
    x = n(rng);
    norm += static_cast<double>(x) * x;
  }
  const auto inv = static_cast<float>(1.0 / std::sqrt(norm));
  for (float& x : v) x *= inv;
  return v;
}

long EnvLong(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long parsed = std::strtol(v, &end, 10);
  return (end != nullptr && *end == '\0') ? parsed : fallback;
}

std::filesystem::path CacheDir() {
  const char* env = std::getenv("LOCOMEM_BENCH_CACHE");
  std::filesystem::path dir = env != nullptr && *env != '\0' ? env : "/tmp/locomem-bench";
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path FreshTempDir(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("locomem-bench-" + name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

ClusteredUnits::ClusteredUnits(int dim, int clusters, std::uint64_t seed, double noise)
    : dim_(dim), sigma_(std::sqrt(noise / static_cast<double>(dim))) {
  std::mt19937_64 rng(seed);
  for (int c = 0; c < clusters; ++c) centres_.push_back(RandomUnit(dim, rng));
}

std::vector<float> ClusteredUnits::Draw(std::size_t cluster, std::mt19937_64& rng) const {
  std::normal_distribution<double> n(0.0, sigma_);
  std::vector<float> v = centres_[cluster % centres_.size()];
  double norm = 0;
  for (float& x : v) {
    x = static_cast<float>(x + n(rng));
    norm += static_cast<double>(x) * x;
  }
  const auto inv = static_cast<float>(1.0 / std::sqrt(norm));
  for (float& x : v) x *= inv;
  return v;
}

memory::DecisionRecord SyntheticDecisionRecord(const std::string& ns) {
  memory::DecisionRecord r;
  r.ns = ns;
  r.command = "I'm climbing down the ladder now";
  r.grid_sha256 = std::string(64, 'c');
  for (auto s : {memory::EvidenceSource::kCommand, memory::EvidenceSource::kFrameCues,
                 memory::EvidenceSource::kFrameModel, memory::EvidenceSource::kStmPrior,
                 memory::EvidenceSource::kPlaceMemory, memory::EvidenceSource::kRetrieved,
                 memory::EvidenceSource::kFused}) {
    memory::SourceDistribution d;
    d.source = s;
    for (int i = 0; i < kModeCount; ++i) d.p[static_cast<std::size_t>(i)] = 0.0123456789 * (i + 1);
    r.evidence.push_back(d);
  }
  r.guard = memory::GuardAction::kAllowed;
  r.timings = {{"stm_read", 0.05}, {"embed", 1.2}, {"place_recall", 0.3}, {"perceive", 2.1}, {"guard", 0.01}};
  r.backend = "local";
  r.model_id = "local";
  r.calibration_model_id = "cold-default-1";
  r.config_hash = std::string(64, 'd');
  return r;
}

LtmEvent RandomLtmEvent(std::mt19937_64& rng, int dim, const std::string& ns, double timestamp) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LtmEvent e;
  e.ns = ns;
  e.text_embedding = RandomUnit(dim, rng);
  e.image_embedding = RandomUnit(dim, rng);
  e.mode = ModeAt(static_cast<int>(rng() % kModeCount));
  e.scores.confidence = u(rng);
  e.scores.vagueness = u(rng);
  e.scores.discrepancy = u(rng);
  e.scores.importance = 0.3 + 0.7 * u(rng);
  e.command = "I'm walking forward.";
  e.summary = "benchmark event";
  e.timestamp = timestamp;
  e.session_id = "bench";
  return e;
}

std::int64_t ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

void SetLatencyCounters(benchmark::State& state, const loadgen::Histogram& h, const std::string& prefix) {
  const auto ms = [](std::int64_t us) { return static_cast<double>(us) / 1000.0; };
  state.counters[prefix + "p50_ms"] = ms(h.ValueAtPercentile(50));
  state.counters[prefix + "p90_ms"] = ms(h.ValueAtPercentile(90));
  state.counters[prefix + "p99_ms"] = ms(h.ValueAtPercentile(99));
  state.counters[prefix + "max_ms"] = ms(h.max());
}

}  // namespace locomem::bench
