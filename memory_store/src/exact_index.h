// Exact cosine index: the oracle for HnswIndex, and the default index.
//
// Vectors live row-major in fixed-size blocks of unit rows (about 1 MiB of
// floats each, at most kMaxBlockRows rows); removal
// swaps the last row into the hole. Blocks, not one growing buffer: growing a
// contiguous buffer copies every row into freshly faulted memory under the
// store's exclusive lock (at 4,096 rows of 768-d, over 100 ms on the
// reference VM, a stall every prediction behind it waited for); a new block
// costs one allocation whose pages fault in as rows are appended.
// Beside every float row the index keeps an
// int8 copy (per-row scale) so that a search over many rows reads a quarter
// of the bytes (the float scan at 100k x 768 is memory-bandwidth bound):
//
//   1. approximate score a_r = s_r * s_q * <q8, x8_r> for every row;
//   2. exact float dot for the best C approximate rows -> k-th best exact T;
//   3. exact float dot for every other row whose upper bound a_r + e_r >= T,
//      where e_r bounds the quantisation error (see exact_index.cc).
//
// Step 3 makes the result identical to a full float scan: a row that is not
// re-scored has an exact score strictly below T. Similarities are always the
// float dot of the unit rows, never the approximation. Below
// kQuantizedMinRows rows the float scan is used directly.
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "locomem/memory/vector_index.h"

namespace locomem::memory {

class ExactIndex final : public VectorIndex {
 public:
  /// Row count from which Search uses the quantised pre-scan.
  static constexpr std::size_t kQuantizedMinRows = 512;
  /// Rows per storage block at most (small dimensions); large dimensions
  /// get fewer, so that a block stays about 1 MiB of floats.
  static constexpr std::size_t kMaxBlockRows = 1024;

  explicit ExactIndex(int dimension);

  int dimension() const override { return dim_; }
  std::size_t size() const override { return labels_.size(); }
  Status Add(std::int64_t label, std::span<const float> vector) override;
  Status Remove(std::int64_t label) override;
  Result<std::vector<IndexHit>> Search(std::span<const float> query, std::size_t k) const override;

 private:
  std::vector<IndexHit> SearchFloat(const std::vector<float>& unit, std::size_t k) const;
  std::vector<IndexHit> SearchQuantized(const std::vector<float>& unit, std::size_t k) const;

  /// block_rows_ rows of floats and of their int8 codes (uninitialised until written).
  struct Block {
    std::unique_ptr<float[]> data;
    std::unique_ptr<std::int8_t[]> codes;
  };
  [[nodiscard]] float* FloatRow(std::size_t row) const;
  [[nodiscard]] std::int8_t* CodeRow(std::size_t row) const;

  int dim_;
  std::size_t block_rows_;            // rows per block
  std::vector<Block> blocks_;         // row r in blocks_[r / block_rows_], unit floats + codes
  std::vector<float> scales_;         // per row: max |x| / 127
  std::vector<float> l1_;             // per row: L1 norm of the dequantised row
  std::vector<std::int64_t> labels_;  // row -> label
  std::unordered_map<std::int64_t, std::size_t> rows_;  // label -> row
};

}  // namespace locomem::memory
