// Frame decoding of a 700x700 3x3 grid (locomem::agent::DecodeGrid: header
// probe, limits, decode at 1/2 scale straight through libjpeg, split into
// nine frames) beside raw cv::imdecode of the same bytes at full size (the
// pipeline benchmark's reference) and at DecodeGrid's 1/2 scale (what
// DecodeGrid cost when it decoded through OpenCV; the pixels are the same).
#include <opencv2/imgcodecs.hpp>

#include "bench_support.h"
#include "locomem/agent/frames.h"

namespace {

using namespace locomem;

void BM_DecodeGrid(benchmark::State& state, const std::string& grid) {
  for (auto _ : state) {
    auto frames = agent::DecodeGrid(grid);
    if (!frames.ok()) {
      state.SkipWithError(frames.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(frames->frames[8].data);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * grid.size()));
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RawImdecode(benchmark::State& state, const std::string& grid) {
  const cv::Mat bytes(1, static_cast<int>(grid.size()), CV_8U, const_cast<char*>(grid.data()));
  for (auto _ : state) {
    cv::Mat m = cv::imdecode(bytes, cv::IMREAD_COLOR);
    benchmark::DoNotOptimize(m.data);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * grid.size()));
}

void BM_RawImdecodeHalf(benchmark::State& state, const std::string& grid) {
  const cv::Mat bytes(1, static_cast<int>(grid.size()), CV_8U, const_cast<char*>(grid.data()));
  for (auto _ : state) {
    cv::Mat m = cv::imdecode(bytes, cv::IMREAD_REDUCED_COLOR_2 | cv::IMREAD_IGNORE_ORIENTATION);
    benchmark::DoNotOptimize(m.data);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * grid.size()));
}

void BM_ProbeImage(benchmark::State& state, const std::string& grid) {
  for (auto _ : state) benchmark::DoNotOptimize(agent::ProbeImage(grid));
}

}  // namespace

int main(int argc, char** argv) {
  bench::UseServiceImageThreads();
  benchmark::Initialize(&argc, argv);
  static const std::string synthetic = bench::SyntheticGrid();
  benchmark::RegisterBenchmark("Frames/DecodeGrid/synthetic", BM_DecodeGrid, synthetic)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("Frames/RawImdecode/synthetic", BM_RawImdecode, synthetic)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("Frames/RawImdecodeHalf/synthetic", BM_RawImdecodeHalf, synthetic)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("Frames/ProbeImage/synthetic", BM_ProbeImage, synthetic);
  static const auto dataset = bench::DatasetGrid();
  if (dataset) {
    benchmark::RegisterBenchmark("Frames/DecodeGrid/dataset", BM_DecodeGrid, *dataset)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("Frames/RawImdecode/dataset", BM_RawImdecode, *dataset)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("Frames/RawImdecodeHalf/dataset", BM_RawImdecodeHalf, *dataset)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
