// Dot-product kernels for the vector indexes, chosen at run time: the int8
// rows by AVX-512 VNNI, else AVX2, the floats by AVX2+FMA, when the CPU has
// them; portable C++ otherwise. The binaries are built for
// baseline x86-64 (a Debian package must run on any amd64 CPU), so the fast
// paths are compiled with per-function target attributes and selected once
// per process by CPU feature detection.
//
// All functions are pure and thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

namespace locomem::memory::simd {

/// sum a[i] * b[i] over n floats.
float DotF32(const float* a, const float* b, std::size_t n);

/// For each of `rows` int8 rows of `dim` values stored contiguously
/// (row-major), out[r] = sum row[r][i] * query[i], exactly (int32 never
/// overflows: |value| <= 127 and dim <= 65536 gives < 2^31).
void DotI8Rows(const std::int8_t* data, std::size_t rows, std::size_t dim, const std::int8_t* query,
               std::int32_t* out);

/// The int8 row kernels. Every kernel gives exactly the portable result
/// (integer sums), so which one runs never changes an answer.
enum class I8Kernel { kGeneric, kAvx2, kAvx512Vnni };

/// Whether this CPU runs `kernel`.
bool Supports(I8Kernel kernel);
/// The kernel DotI8Rows uses on this CPU: the fastest supported one.
I8Kernel SelectedI8Kernel();
/// DotI8Rows by a given kernel (for tests and benchmarks); `kernel` must be
/// supported (Supports), else the portable kernel runs.
void DotI8RowsWith(I8Kernel kernel, const std::int8_t* data, std::size_t rows, std::size_t dim,
                   const std::int8_t* query, std::int32_t* out);

/// hnswlib distance function for unit vectors: 1 - dot(a, b); `dim` points to
/// a std::size_t holding the dimension (hnswlib's DISTFUNC signature).
float InnerProductDistance(const void* a, const void* b, const void* dim);

}  // namespace locomem::memory::simd
