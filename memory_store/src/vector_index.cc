#include "locomem/memory/vector_index.h"

#include <cmath>
#include <string>

#include "exact_index.h"
#include "hnsw_index.h"

namespace locomem::memory {

std::string_view IndexKindName(IndexKind kind) {
  return kind == IndexKind::kHnsw ? "hnsw" : "exact";
}

Result<IndexKind> ParseIndexKind(std::string_view name) {
  if (name == "exact") return IndexKind::kExact;
  if (name == "hnsw") return IndexKind::kHnsw;
  return InvalidArgument("unknown index kind '" + std::string(name) + "' (expected exact or hnsw)");
}

Status VectorIndex::AddMany(std::span<const std::int64_t> labels, std::span<const std::vector<float>> vectors,
                            int /*threads*/) {
  if (labels.size() != vectors.size()) return InvalidArgument("AddMany: labels and vectors differ in count");
  for (std::size_t i = 0; i < labels.size(); ++i) LOCOMEM_RETURN_IF_ERROR(Add(labels[i], vectors[i]));
  return Status::Ok();
}

std::unique_ptr<VectorIndex> MakeVectorIndex(IndexKind kind, int dimension, const HnswParams& params) {
  if (kind == IndexKind::kHnsw) return std::make_unique<HnswIndex>(dimension, params);
  return std::make_unique<ExactIndex>(dimension);
}

namespace {
/// The squared L2 norm of a vector that can be normalised; INVALID_ARGUMENT
/// (naming `what`) when it is empty, has a non-finite value or is zero.
Result<double> NormalizableSquaredNorm(std::span<const float> v, std::string_view what) {
  if (v.empty()) return InvalidArgument(std::string(what) + " is empty");
  double sum = 0.0;
  for (float x : v) {
    if (!std::isfinite(x)) return InvalidArgument(std::string(what) + " contains a non-finite value");
    sum += static_cast<double>(x) * static_cast<double>(x);
  }
  if (!(sum > 0.0)) return InvalidArgument(std::string(what) + " has zero norm");
  return sum;
}
}  // namespace

Status CheckNormalizable(std::span<const float> v, std::string_view what) {
  return NormalizableSquaredNorm(v, what).status();
}

Result<std::vector<float>> NormalizeL2(std::span<const float> v, std::string_view what) {
  LOCOMEM_ASSIGN_OR_RETURN(const double sum, NormalizableSquaredNorm(v, what));
  const double inv = 1.0 / std::sqrt(sum);
  std::vector<float> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<float>(static_cast<double>(v[i]) * inv);
  return out;
}

}  // namespace locomem::memory
