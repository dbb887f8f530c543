// HNSW index over hnswlib (Debian's header-only libhnswlib-dev) on unit
// vectors, distance = 1 - cosine (an inner-product space whose distance
// kernel is chosen at run time, simd_dot.h). Removal uses markDelete (the slot
// stays in the graph, excluded from results). Capacity grows by doubling.
// hnswlib reports errors by throwing; this wrapper converts every exception
// into a Status so none crosses the library boundary.
//
// The graph can be written to and read back from a file (SaveGraph /
// LoadGraph) so that a store does not rebuild it at every start; the file
// format is hnswlib's own, integrity-checked by the caller (hnsw_persist.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include "locomem/memory/vector_index.h"

namespace hnswlib {
template <typename T>
class HierarchicalNSW;
}  // namespace hnswlib

namespace locomem::memory {

class UnitInnerProductSpace;

class HnswIndex final : public VectorIndex {
 public:
  HnswIndex(int dimension, const HnswParams& params);
  ~HnswIndex() override;

  /// Reads a graph written by SaveGraph. FAILED_PRECONDITION when the file
  /// does not hold a `dimension`-d graph, DATA_LOSS when hnswlib rejects it.
  /// The caller must have verified the file's checksum: hnswlib does not
  /// validate the link lists it reads.
  static Result<std::unique_ptr<HnswIndex>> LoadGraph(const std::string& path, int dimension,
                                                      const HnswParams& params);

  int dimension() const override { return dim_; }
  std::size_t size() const override { return live_.size(); }
  Status Add(std::int64_t label, std::span<const float> vector) override;
  Status AddMany(std::span<const std::int64_t> labels, std::span<const std::vector<float>> vectors,
                 int threads) override;
  Status Remove(std::int64_t label) override;
  Result<std::vector<IndexHit>> Search(std::span<const float> query, std::size_t k) const override;

  /// Writes the graph (vectors, links, deletion marks) to `path` (hnswlib format).
  Status SaveGraph(const std::string& path) const;
  /// Live labels (unordered).
  const std::unordered_set<std::int64_t>& live_labels() const { return live_; }
  /// The stored unit vector of a live label (NOT_FOUND otherwise).
  Result<std::vector<float>> StoredVector(std::int64_t label) const;
  /// The graph's own build parameters (M, ef_construction) as read or built.
  std::size_t graph_m() const;
  std::size_t graph_ef_construction() const;

 private:
  HnswIndex(int dimension, const HnswParams& params, std::unique_ptr<UnitInnerProductSpace> space);
  Status ReserveFor(std::size_t new_slots);

  int dim_;
  HnswParams params_;
  std::unique_ptr<UnitInnerProductSpace> space_;
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> graph_;
  std::size_t capacity_ = 0;
  std::size_t slots_used_ = 0;  // includes deleted slots
  std::unordered_set<std::int64_t> live_;
  std::unordered_set<std::int64_t> deleted_;
};

}  // namespace locomem::memory
