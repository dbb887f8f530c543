// HNSW index over hnswlib (Debian's header-only libhnswlib-dev), inner-product
// space on unit vectors, so distance = 1 - cosine. Removal uses markDelete
// (the slot stays in the graph, excluded from results). Capacity grows by
// doubling. hnswlib reports errors by throwing; this wrapper converts every
// exception into a Status so none crosses the library boundary.
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_set>

#include "locomem/memory/vector_index.h"

namespace hnswlib {
template <typename T>
class HierarchicalNSW;
class InnerProductSpace;
}  // namespace hnswlib

namespace locomem::memory {

class HnswIndex final : public VectorIndex {
 public:
  HnswIndex(int dimension, const HnswParams& params);
  ~HnswIndex() override;

  int dimension() const override { return dim_; }
  std::size_t size() const override { return live_.size(); }
  Status Add(std::int64_t label, std::span<const float> vector) override;
  Status Remove(std::int64_t label) override;
  Result<std::vector<IndexHit>> Search(std::span<const float> query, std::size_t k) const override;

 private:
  int dim_;
  HnswParams params_;
  std::unique_ptr<hnswlib::InnerProductSpace> space_;
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph_;
  std::size_t capacity_ = 0;
  std::size_t slots_used_ = 0;  // includes deleted slots
  std::unordered_set<std::int64_t> live_;
  std::unordered_set<std::int64_t> deleted_;
};

}  // namespace locomem::memory
