// The int8 row kernels give exactly the portable result on this CPU, at the
// lengths the indexes use (text and image embeddings, padded frame codes)
// and at awkward ones (tails shorter than one vector), with extreme codes.
#include "simd_dot.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace locomem::memory::simd {
namespace {

std::vector<std::int8_t> RandomCodes(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> code(-127, 127);
  std::vector<std::int8_t> v(n);
  for (auto& c : v) c = static_cast<std::int8_t>(code(rng));
  return v;
}

std::vector<std::int32_t> Dots(I8Kernel kernel, const std::vector<std::int8_t>& data, std::size_t rows,
                               std::size_t dim, const std::vector<std::int8_t>& query) {
  std::vector<std::int32_t> out(rows, -1);
  DotI8RowsWith(kernel, data.data(), rows, dim, query.data(), out.data());
  return out;
}

TEST(SimdDot, EveryInt8KernelGivesThePortableSums) {
  std::mt19937 rng(7);
  int compared = 0;
  for (I8Kernel kernel : {I8Kernel::kAvx2, I8Kernel::kAvx512Vnni}) {
    if (!Supports(kernel)) continue;
    for (std::size_t dim : {1, 7, 31, 63, 64, 65, 127, 128, 200, 256, 372, 384, 768, 1000}) {
      const std::size_t rows = 13;
      const auto data = RandomCodes(rows * dim, rng);
      const auto query = RandomCodes(dim, rng);
      EXPECT_EQ(Dots(kernel, data, rows, dim, query), Dots(I8Kernel::kGeneric, data, rows, dim, query))
          << "kernel " << static_cast<int>(kernel) << ", dim " << dim;
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512 VNNI";
}

TEST(SimdDot, ExtremeCodesSumExactly) {
  // All +127 against all -127 at the largest length used: the most negative
  // sum; all -127 against all -127: the most positive. The VNNI kernel's
  // biased lanes wrap here and must still come back exact.
  const std::size_t dim = 65536;
  const std::vector<std::int8_t> plus(dim, 127), minus(dim, -127);
  for (I8Kernel kernel : {I8Kernel::kGeneric, I8Kernel::kAvx2, I8Kernel::kAvx512Vnni}) {
    if (!Supports(kernel)) continue;
    EXPECT_EQ(Dots(kernel, plus, 1, dim, minus)[0], -127 * 127 * 65536);
    EXPECT_EQ(Dots(kernel, minus, 1, dim, minus)[0], 127 * 127 * 65536);
  }
}

TEST(SimdDot, TheSelectedKernelIsTheFastestSupported) {
  const I8Kernel selected = SelectedI8Kernel();
  EXPECT_TRUE(Supports(selected));
  if (Supports(I8Kernel::kAvx512Vnni)) {
    EXPECT_EQ(selected, I8Kernel::kAvx512Vnni);
  }
  std::mt19937 rng(11);
  const auto data = RandomCodes(5 * 256, rng);
  const auto query = RandomCodes(256, rng);
  std::vector<std::int32_t> out(5);
  DotI8Rows(data.data(), 5, 256, query.data(), out.data());
  EXPECT_EQ(out, Dots(I8Kernel::kGeneric, data, 5, 256, query));
}

}  // namespace
}  // namespace locomem::memory::simd
