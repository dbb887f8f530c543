// Shared fixtures of the locomem benchmarks: test grids, random unit
// vectors, environment knobs, a cache directory, and latency percentile
// counters (the HDR-style histogram of locomem-loadgen).
//
// Everything here is deterministic for a given seed, so two runs of a
// benchmark measure the same work.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "locomem/loadgen/histogram.h"
#include "locomem/types.h"

namespace locomem::memory {
struct DecisionRecord;
}  // namespace locomem::memory

namespace locomem::bench {

/// OpenCV on one thread per operation, as the services run it by default
/// (`server.image_threads: 1`, agent/image_threads.h): the in-process
/// benchmarks then time the configuration that is deployed, and OpenCV's
/// pool does not spin beside the timed thread.
void UseServiceImageThreads();

/// main() of a benchmark binary: UseServiceImageThreads, then Google
/// Benchmark's usual flags and run.
int RunBenchmarks(int argc, char** argv);

/// A 700x700 JPEG grid rendered by locomem_synth (seeded), like the dataset's.
std::string SyntheticGrid(std::uint64_t seed = 1);
/// Several synthetic events (command + grid) of a plausible walk.
struct BenchEvent {
  std::string command;
  std::string grid;
};
std::vector<BenchEvent> SyntheticEvents(int count, std::uint64_t seed = 1);
/// The first grid of the recording LOCOMEM_DATASET names (DIR/data.json and
/// DIR/images/) when it exists; nullopt otherwise (benchmarks skip it).
std::optional<std::string> DatasetGrid();

/// `dim` floats drawn from N(0,1) and scaled to unit length.
std::vector<float> RandomUnit(int dim, std::mt19937_64& rng);

/// Unit vectors with neighbourhood structure, as embeddings of similar
/// events have: `clusters` random unit centres; a draw is a centre plus
/// isotropic noise whose energy is `noise` times the centre's, normalised.
/// Two draws of one cluster then have cosine ~ 1 / (1 + noise) (0.4 for the
/// default 1.5), draws of different clusters ~ 0.
class ClusteredUnits {
 public:
  ClusteredUnits(int dim, int clusters, std::uint64_t seed, double noise = 1.5);
  /// A draw from cluster `cluster` (mod the cluster count).
  std::vector<float> Draw(std::size_t cluster, std::mt19937_64& rng) const;
  std::size_t clusters() const { return centres_.size(); }

 private:
  int dim_;
  double sigma_;
  std::vector<std::vector<float>> centres_;
};

/// Integer environment knob with a default (e.g. LOCOMEM_BENCH_LTM_MAX).
long EnvLong(const char* name, long fallback);

/// Directory for cached fixtures: $LOCOMEM_BENCH_CACHE or /tmp/locomem-bench (created).
std::filesystem::path CacheDir();
/// A fresh empty directory under the system temp dir (removed by the caller).
std::filesystem::path FreshTempDir(const std::string& name);

/// A decision record as the service writes one for an STM+LTM event (every
/// evidence source, stage timings, versions), in namespace `ns`; the
/// decision benchmarks set its ids, times and chain.
memory::DecisionRecord SyntheticDecisionRecord(const std::string& ns);

/// A valid LTM event with random 768-d embeddings (the dimension is `dim`).
LtmEvent RandomLtmEvent(std::mt19937_64& rng, int dim, const std::string& ns, double timestamp);

/// CPU time consumed by the calling thread, in microseconds. Per-iteration
/// percentiles use it so that other processes on a shared machine do not
/// inflate them (wall time is in Google Benchmark's own columns).
std::int64_t ThreadCpuMicros();

/// Sets p50_ms / p90_ms / p99_ms / max_ms counters from a histogram of
/// microseconds (per-iteration latencies measured by the benchmark).
void SetLatencyCounters(benchmark::State& state, const loadgen::Histogram& micros,
                        const std::string& prefix = "");

}  // namespace locomem::bench
