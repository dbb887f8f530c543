// The vector indexes' dot-product kernels, each kernel this CPU runs side by
// side in one process: the int8 pre-scan of the exact index (20,000 rows of
// 256 codes, a text index of that many events, against one query) and the
// 81 frame-pair products of one set-similarity re-rank (9 x 9 frames of 384
// codes). Every int8 kernel gives the same sums
// (tests/memory/simd_dot_test.cc), so the fastest is chosen at run time.
#include <random>
#include <vector>

#include "bench_support.h"
#include "simd_dot.h"

namespace {

using locomem::memory::simd::I8Kernel;

std::vector<std::int8_t> RandomCodes(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> code(-127, 127);
  std::vector<std::int8_t> v(n);
  for (auto& c : v) c = static_cast<std::int8_t>(code(rng));
  return v;
}

/// Args: rows, codes per row, queries (each query scans every row).
void BM_Int8Rows(benchmark::State& state, I8Kernel kernel) {
  if (!locomem::memory::simd::Supports(kernel)) {
    state.SkipWithError("this CPU does not run the kernel");
    return;
  }
  const auto rows = static_cast<std::size_t>(state.range(0));
  const auto dim = static_cast<std::size_t>(state.range(1));
  const auto queries = static_cast<std::size_t>(state.range(2));
  std::mt19937 rng(3);
  const auto data = RandomCodes(rows * dim, rng);
  const auto query = RandomCodes(queries * dim, rng);
  std::vector<std::int32_t> out(rows * queries);
  for (auto _ : state) {
    for (std::size_t q = 0; q < queries; ++q) {
      locomem::memory::simd::DotI8RowsWith(kernel, data.data(), rows, dim, query.data() + q * dim,
                                           out.data() + q * rows);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(rows * queries));
}

void Shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"rows", "dim", "queries"});
  b->Args({20000, 256, 1});  // the exact index's pre-scan
  b->Args({9, 384, 9});      // one frame-set similarity
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK_CAPTURE(BM_Int8Rows, generic, I8Kernel::kGeneric)->Name("Kernels/Int8Rows/generic")->Apply(Shapes);
BENCHMARK_CAPTURE(BM_Int8Rows, avx2, I8Kernel::kAvx2)->Name("Kernels/Int8Rows/avx2")->Apply(Shapes);
BENCHMARK_CAPTURE(BM_Int8Rows, avx512vnni, I8Kernel::kAvx512Vnni)
    ->Name("Kernels/Int8Rows/avx512vnni")
    ->Apply(Shapes);

}  // namespace
BENCHMARK_MAIN();
