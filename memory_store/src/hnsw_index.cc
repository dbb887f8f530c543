#include "hnsw_index.h"

#include <hnswlib/hnswlib.h>

#include <algorithm>
#include <exception>
#include <string>

namespace locomem::memory {

HnswIndex::HnswIndex(int dimension, const HnswParams& params)
    : dim_(std::max(1, dimension)),
      params_(params),
      space_(std::make_unique<hnswlib::InnerProductSpace>(static_cast<std::size_t>(dim_))),
      capacity_(std::max<std::size_t>(16, params.initial_capacity)) {
  params_.m = std::max<std::size_t>(2, params_.m);
  params_.ef_construction = std::max<std::size_t>(params_.m, params_.ef_construction);
  graph_ = std::make_unique<hnswlib::HierarchicalNSW<float>>(space_.get(), capacity_, params_.m,
                                                             params_.ef_construction);
  graph_->setEf(std::max<std::size_t>(1, params_.ef_search));
}

HnswIndex::~HnswIndex() = default;

Status HnswIndex::Add(std::int64_t label, std::span<const float> vector) {
  if (static_cast<int>(vector.size()) != dim_) {
    return InvalidArgument("vector has dimension " + std::to_string(vector.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  if (live_.count(label) != 0)
    return {StatusCode::kAlreadyExists, "label " + std::to_string(label) + " exists"};
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(vector, "vector"));
  try {
    if (deleted_.count(label) != 0) {
      // Re-adding a removed label: hnswlib unmarks and updates the slot in place.
      graph_->addPoint(unit.data(), static_cast<hnswlib::labeltype>(label));
      deleted_.erase(label);
    } else {
      if (slots_used_ >= capacity_) {
        capacity_ *= 2;
        graph_->resizeIndex(capacity_);
      }
      graph_->addPoint(unit.data(), static_cast<hnswlib::labeltype>(label));
      ++slots_used_;
    }
  } catch (const std::exception& e) {
    return Internal(std::string("hnswlib addPoint failed: ") + e.what());
  }
  live_.insert(label);
  return Status::Ok();
}

Status HnswIndex::Remove(std::int64_t label) {
  if (live_.count(label) == 0) return NotFound("label " + std::to_string(label) + " is not in the index");
  try {
    graph_->markDelete(static_cast<hnswlib::labeltype>(label));
  } catch (const std::exception& e) {
    return Internal(std::string("hnswlib markDelete failed: ") + e.what());
  }
  live_.erase(label);
  deleted_.insert(label);
  return Status::Ok();
}

Result<std::vector<IndexHit>> HnswIndex::Search(std::span<const float> query, std::size_t k) const {
  if (static_cast<int>(query.size()) != dim_) {
    return InvalidArgument("query has dimension " + std::to_string(query.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(query, "query"));
  std::vector<IndexHit> hits;
  k = std::min(k, live_.size());
  if (k == 0) return hits;
  try {
    // searchKnn uses max(ef, k) as its beam width.
    auto queue = graph_->searchKnn(unit.data(), k);
    hits.resize(queue.size());
    for (std::size_t i = queue.size(); i > 0; --i) {  // the queue pops farthest first
      const auto& [distance, label] = queue.top();
      hits[i - 1] = {static_cast<std::int64_t>(label), 1.0F - distance};
      queue.pop();
    }
  } catch (const std::exception& e) {
    return Internal(std::string("hnswlib searchKnn failed: ") + e.what());
  }
  return hits;
}

}  // namespace locomem::memory
