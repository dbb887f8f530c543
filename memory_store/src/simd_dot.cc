#include "simd_dot.h"

#include <immintrin.h>

#include <initializer_list>

namespace locomem::memory::simd {
namespace {

// ---------------------------------------------------------------- portable

float DotF32Generic(const float* a, const float* b, std::size_t n) {
  // Four partial sums let the compiler keep several multiplies in flight.
  float s0 = 0.0F, s1 = 0.0F, s2 = 0.0F, s3 = 0.0F;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

void DotI8RowsGeneric(const std::int8_t* data, std::size_t rows, std::size_t dim, const std::int8_t* query,
                      std::int32_t* out) {
  for (std::size_t r = 0; r < rows; ++r) {
    const std::int8_t* row = data + r * dim;
    std::int32_t sum = 0;
    for (std::size_t i = 0; i < dim; ++i) sum += static_cast<std::int32_t>(row[i]) * query[i];
    out[r] = sum;
  }
}

// ---------------------------------------------------------------- AVX2 + FMA

__attribute__((target("avx2,fma"))) float HorizontalSum(__m256 v) {
  const __m128 lo = _mm256_castps256_ps128(v);
  const __m128 hi = _mm256_extractf128_ps(v, 1);
  __m128 s = _mm_add_ps(lo, hi);
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_shuffle_ps(s, s, 0x55));
  return _mm_cvtss_f32(s);
}

__attribute__((target("avx2,fma"))) float DotF32Avx2(const float* a, const float* b, std::size_t n) {
  __m256 acc0 = _mm256_setzero_ps();
  __m256 acc1 = _mm256_setzero_ps();
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    acc0 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i), _mm256_loadu_ps(b + i), acc0);
    acc1 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i + 8), _mm256_loadu_ps(b + i + 8), acc1);
  }
  for (; i + 8 <= n; i += 8) acc0 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i), _mm256_loadu_ps(b + i), acc0);
  float sum = HorizontalSum(_mm256_add_ps(acc0, acc1));
  for (; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

__attribute__((target("avx2"))) std::int32_t HorizontalSumI32(__m256i v) {
  const __m128i lo = _mm256_castsi256_si128(v);
  const __m128i hi = _mm256_extracti128_si256(v, 1);
  __m128i s = _mm_add_epi32(lo, hi);
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
  return _mm_cvtsi128_si32(s);
}

__attribute__((target("avx2"))) void DotI8RowsAvx2(const std::int8_t* data, std::size_t rows, std::size_t dim,
                                                   const std::int8_t* query, std::int32_t* out) {
  // Sign-extend 16 int8 to int16 and multiply-add pairs into int32 lanes
  // (vpmaddwd): exact, 16 products per instruction.
  const std::size_t body = dim - dim % 32;
  for (std::size_t r = 0; r < rows; ++r) {
    const std::int8_t* row = data + r * dim;
    __m256i acc0 = _mm256_setzero_si256();
    __m256i acc1 = _mm256_setzero_si256();
    for (std::size_t i = 0; i < body; i += 32) {
      const __m256i x0 = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i)));
      const __m256i q0 = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(query + i)));
      const __m256i x1 =
          _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i + 16)));
      const __m256i q1 =
          _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(query + i + 16)));
      acc0 = _mm256_add_epi32(acc0, _mm256_madd_epi16(x0, q0));
      acc1 = _mm256_add_epi32(acc1, _mm256_madd_epi16(x1, q1));
    }
    std::int32_t sum = HorizontalSumI32(_mm256_add_epi32(acc0, acc1));
    for (std::size_t i = body; i < dim; ++i) sum += static_cast<std::int32_t>(row[i]) * query[i];
    out[r] = sum;
  }
}

// ---------------------------------------------------------------- AVX-512 VNNI

__attribute__((target("avx512f,avx2"))) std::int32_t HorizontalSumI32x16(__m512i v) {
  // Masked extracts, not _mm512_reduce_add_epi32 or a cast: GCC 12's unmasked ones
  // read an "undefined" register and trip -Werror=uninitialized.
  const __m256i lo = _mm512_maskz_extracti64x4_epi64(0xFF, v, 0);
  const __m256i hi = _mm512_maskz_extracti64x4_epi64(0xFF, v, 1);
  return HorizontalSumI32(_mm256_add_epi32(lo, hi));
}

__attribute__((target("avx512f,avx512bw,avx512vnni"))) void DotI8RowsVnni(const std::int8_t* data,
                                                                          std::size_t rows, std::size_t dim,
                                                                          const std::int8_t* query,
                                                                          std::int32_t* out) {
  // vpdpbusd multiplies unsigned by signed bytes, 64 products per
  // instruction. The row's bytes are made unsigned by adding 128 (xor 0x80):
  // sum (x + 128) q = sum x q + 128 sum q, so 128 sum q is taken back off.
  // The int32 lanes wrap, but the true result fits int32 (simd_dot.h), so the
  // wrapped arithmetic below gives it exactly.
  const std::size_t body = dim - dim % 64;
  const std::size_t tail = dim % 64;
  const __mmask64 tail_mask = tail == 0 ? 0 : (~std::uint64_t{0} >> (64 - tail));
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80));
  const __m512i ones = _mm512_set1_epi8(1);
  __m512i qsum_acc = _mm512_setzero_si512();
  for (std::size_t i = 0; i < body; i += 64)
    qsum_acc = _mm512_dpbusd_epi32(qsum_acc, ones, _mm512_loadu_si512(query + i));
  // Masked-off bytes load as zero: the query's are 0, so whatever the row's
  // tail becomes, its products are 0.
  const __m512i q_tail = _mm512_maskz_loadu_epi8(tail_mask, query + body);
  if (tail != 0) qsum_acc = _mm512_dpbusd_epi32(qsum_acc, ones, q_tail);
  const auto offset = static_cast<std::uint32_t>(HorizontalSumI32x16(qsum_acc)) * 128U;
  for (std::size_t r = 0; r < rows; ++r) {
    const std::int8_t* row = data + r * dim;
    __m512i acc0 = _mm512_setzero_si512();
    __m512i acc1 = _mm512_setzero_si512();
    std::size_t i = 0;
    for (; i + 128 <= body; i += 128) {
      acc0 = _mm512_dpbusd_epi32(acc0, _mm512_xor_si512(_mm512_loadu_si512(row + i), flip),
                                 _mm512_loadu_si512(query + i));
      acc1 = _mm512_dpbusd_epi32(acc1, _mm512_xor_si512(_mm512_loadu_si512(row + i + 64), flip),
                                 _mm512_loadu_si512(query + i + 64));
    }
    if (i < body) {
      acc0 = _mm512_dpbusd_epi32(acc0, _mm512_xor_si512(_mm512_loadu_si512(row + i), flip),
                                 _mm512_loadu_si512(query + i));
    }
    if (tail != 0) {
      acc1 = _mm512_dpbusd_epi32(acc1, _mm512_xor_si512(_mm512_maskz_loadu_epi8(tail_mask, row + body), flip),
                                 q_tail);
    }
    const auto biased = static_cast<std::uint32_t>(HorizontalSumI32x16(_mm512_add_epi32(acc0, acc1)));
    out[r] = static_cast<std::int32_t>(biased - offset);
  }
}

using I8RowsFn = void (*)(const std::int8_t*, std::size_t, std::size_t, const std::int8_t*, std::int32_t*);

I8RowsFn I8Function(I8Kernel kernel) {
  switch (kernel) {
    case I8Kernel::kAvx512Vnni:
      return DotI8RowsVnni;
    case I8Kernel::kAvx2:
      return DotI8RowsAvx2;
    case I8Kernel::kGeneric:
      break;
  }
  return DotI8RowsGeneric;
}

struct Kernels {
  float (*dot_f32)(const float*, const float*, std::size_t);
  I8Kernel i8;
  I8RowsFn dot_i8_rows;
};

bool CpuSupports(I8Kernel kernel) {
  __builtin_cpu_init();
  switch (kernel) {
    case I8Kernel::kAvx512Vnni:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vnni");
    case I8Kernel::kAvx2:
      return __builtin_cpu_supports("avx2");
    case I8Kernel::kGeneric:
      break;
  }
  return true;
}

const Kernels& Selected() {
  // Initialised once (thread-safe static); read-only afterwards.
  static const Kernels kernels = [] {
    __builtin_cpu_init();
    // The float kernel stays AVX2 even where AVX-512 runs: a wider kernel
    // sums in another order, and the float scores must not depend on the CPU
    // generation more than they do.
    const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    const auto dot_f32 = avx2 ? DotF32Avx2 : DotF32Generic;
    for (I8Kernel k : {I8Kernel::kAvx512Vnni, I8Kernel::kAvx2}) {
      if (CpuSupports(k)) return Kernels{dot_f32, k, I8Function(k)};
    }
    return Kernels{dot_f32, I8Kernel::kGeneric, DotI8RowsGeneric};
  }();
  return kernels;
}

}  // namespace

float DotF32(const float* a, const float* b, std::size_t n) {
  return Selected().dot_f32(a, b, n);
}

void DotI8Rows(const std::int8_t* data, std::size_t rows, std::size_t dim, const std::int8_t* query,
               std::int32_t* out) {
  Selected().dot_i8_rows(data, rows, dim, query, out);
}

bool Supports(I8Kernel kernel) {
  return CpuSupports(kernel);
}

I8Kernel SelectedI8Kernel() {
  return Selected().i8;
}

void DotI8RowsWith(I8Kernel kernel, const std::int8_t* data, std::size_t rows, std::size_t dim,
                   const std::int8_t* query, std::int32_t* out) {
  I8Function(Supports(kernel) ? kernel : I8Kernel::kGeneric)(data, rows, dim, query, out);
}

float InnerProductDistance(const void* a, const void* b, const void* dim) {
  return 1.0F - DotF32(static_cast<const float*>(a), static_cast<const float*>(b),
                       *static_cast<const std::size_t*>(dim));
}

}  // namespace locomem::memory::simd
