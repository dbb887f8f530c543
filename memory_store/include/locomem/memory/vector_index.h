// Vector indexes for LTM retrieval: cosine similarity over L2-normalised
// float vectors, keyed by a 64-bit label (the event's SQLite rowid).
//
// Two implementations, chosen by configuration (IndexKind):
//   - ExactIndex: brute force, the oracle (and the better choice below a few
//     thousand vectors per namespace);
//   - HnswIndex: hnswlib's HNSW graph in inner-product space on normalised
//     vectors (distance 1 - cos), approximate but sub-linear.
//
// Vectors are normalised by the index on Add and Search; callers pass raw
// embeddings. Zero or non-finite vectors are rejected with INVALID_ARGUMENT.
//
// Thread safety: Search is const and may run concurrently with other
// Searches; Add/Remove need exclusive access (the LtmStore holds a
// shared_mutex for this).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/status.h"

namespace locomem::memory {

enum class IndexKind { kExact, kHnsw };

/// "exact" / "hnsw".
std::string_view IndexKindName(IndexKind kind);
/// Parses "exact" or "hnsw" (INVALID_ARGUMENT otherwise).
Result<IndexKind> ParseIndexKind(std::string_view name);

struct HnswParams {
  std::size_t m = 16;                   ///< graph degree
  std::size_t ef_construction = 100;    ///< build-time beam width
  std::size_t ef_search = 96;           ///< query-time beam width (raised to k when smaller)
  std::size_t initial_capacity = 1024;  ///< grown by doubling
};

/// One search result: label and cosine similarity in [-1, 1].
struct IndexHit {
  std::int64_t label = 0;
  float similarity = 0.0F;
};

class VectorIndex {
 public:
  virtual ~VectorIndex() = default;

  virtual int dimension() const = 0;
  /// Number of live (not removed) vectors.
  virtual std::size_t size() const = 0;
  /// Adds a vector. INVALID_ARGUMENT on wrong dimension / zero / non-finite
  /// values; ALREADY_EXISTS if the label is live.
  virtual Status Add(std::int64_t label, std::span<const float> vector) = 0;
  /// Adds labels[i] -> vectors[i] for all i (same errors as Add; stops at the
  /// first error, earlier vectors stay added). `threads` > 1 lets an index
  /// build in parallel (HNSW); the default adds one by one.
  virtual Status AddMany(std::span<const std::int64_t> labels, std::span<const std::vector<float>> vectors,
                         int threads);
  /// NOT_FOUND if the label is not live.
  virtual Status Remove(std::int64_t label) = 0;
  /// Up to k nearest live vectors, most similar first. INVALID_ARGUMENT on a
  /// wrong dimension or a zero / non-finite query.
  virtual Result<std::vector<IndexHit>> Search(std::span<const float> query, std::size_t k) const = 0;
};

/// Builds an empty index of the given kind and dimension (dimension >= 1).
std::unique_ptr<VectorIndex> MakeVectorIndex(IndexKind kind, int dimension, const HnswParams& params = {});

/// Copies `v` scaled to unit L2 norm. INVALID_ARGUMENT when `v` is empty,
/// has a non-finite value or a zero norm. `what` names the vector in messages.
Result<std::vector<float>> NormalizeL2(std::span<const float> v, std::string_view what);

/// The checks of NormalizeL2 without the copy: OK when `v` can be normalised.
Status CheckNormalizable(std::span<const float> v, std::string_view what);

}  // namespace locomem::memory
