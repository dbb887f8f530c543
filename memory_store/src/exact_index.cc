#include "exact_index.h"

#include <Eigen/Core>
#include <algorithm>
#include <string>

namespace locomem::memory {

ExactIndex::ExactIndex(int dimension) : dim_(std::max(1, dimension)) {}

Status ExactIndex::Add(std::int64_t label, std::span<const float> vector) {
  if (static_cast<int>(vector.size()) != dim_) {
    return InvalidArgument("vector has dimension " + std::to_string(vector.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  if (rows_.count(label) != 0)
    return {StatusCode::kAlreadyExists, "label " + std::to_string(label) + " exists"};
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(vector, "vector"));
  rows_[label] = labels_.size();
  labels_.push_back(label);
  data_.insert(data_.end(), unit.begin(), unit.end());
  return Status::Ok();
}

Status ExactIndex::Remove(std::int64_t label) {
  auto it = rows_.find(label);
  if (it == rows_.end()) return NotFound("label " + std::to_string(label) + " is not in the index");
  const std::size_t row = it->second;
  const std::size_t last = labels_.size() - 1;
  const auto d = static_cast<std::size_t>(dim_);
  if (row != last) {
    std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(last * d), d,
                data_.begin() + static_cast<std::ptrdiff_t>(row * d));
    labels_[row] = labels_[last];
    rows_[labels_[row]] = row;
  }
  labels_.pop_back();
  data_.resize(last * d);
  rows_.erase(label);
  return Status::Ok();
}

Result<std::vector<IndexHit>> ExactIndex::Search(std::span<const float> query, std::size_t k) const {
  if (static_cast<int>(query.size()) != dim_) {
    return InvalidArgument("query has dimension " + std::to_string(query.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(query, "query"));
  std::vector<IndexHit> hits;
  const std::size_t n = labels_.size();
  if (n == 0 || k == 0) return hits;
  // One matrix-vector product: rows are unit vectors, so dot == cosine.
  Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(
      data_.data(), static_cast<Eigen::Index>(n), dim_);
  Eigen::Map<const Eigen::VectorXf> q(unit.data(), dim_);
  const Eigen::VectorXf sims = m * q;
  hits.reserve(n);
  for (std::size_t i = 0; i < n; ++i) hits.push_back({labels_[i], sims[static_cast<Eigen::Index>(i)]});
  const std::size_t top = std::min(k, n);
  auto better = [](const IndexHit& a, const IndexHit& b) {
    return a.similarity != b.similarity ? a.similarity > b.similarity : a.label < b.label;
  };
  std::partial_sort(hits.begin(), hits.begin() + static_cast<std::ptrdiff_t>(top), hits.end(), better);
  hits.resize(top);
  return hits;
}

}  // namespace locomem::memory
