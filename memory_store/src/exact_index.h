// Brute-force cosine index: the oracle for HnswIndex. Vectors live row-major
// in one contiguous buffer; removal swaps the last row into the hole.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "locomem/memory/vector_index.h"

namespace locomem::memory {

class ExactIndex final : public VectorIndex {
 public:
  explicit ExactIndex(int dimension);

  int dimension() const override { return dim_; }
  std::size_t size() const override { return labels_.size(); }
  Status Add(std::int64_t label, std::span<const float> vector) override;
  Status Remove(std::int64_t label) override;
  Result<std::vector<IndexHit>> Search(std::span<const float> query, std::size_t k) const override;

 private:
  int dim_;
  std::vector<float> data_;                             // size() * dim_ floats, unit rows
  std::vector<std::int64_t> labels_;                    // row -> label
  std::unordered_map<std::int64_t, std::size_t> rows_;  // label -> row
};

}  // namespace locomem::memory
