#include "hnsw_index.h"

// Without USE_SSE hnswlib compiles out its _mm_prefetch hints, and that is
// the point: HierarchicalNSW::searchBaseLayer (hnswalg.h:214 in 0.6.2)
// prefetches through datal[j + 1] for the last neighbour j too, so on a full
// upper-level link list it reads 4 bytes past the malloc'd block (ASan:
// heap-buffer-overflow from HnswIndex::Add). The SIMD distance kernels this
// also turns off are not used: UnitInnerProductSpace brings its own
// (simd_dot.h). This file is the only one that includes hnswlib, so the
// setting is the same for every instantiation (no ODR split).
#define NO_MANUAL_VECTORIZATION
#include <hnswlib/hnswlib.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "simd_dot.h"

namespace locomem::memory {

/// Inner-product space on unit vectors with the run-time selected kernel
/// (hnswlib's own InnerProductSpace picks AVX only when the whole file is
/// compiled with -mavx, which a portable package cannot do).
class UnitInnerProductSpace final : public hnswlib::SpaceInterface<float> {
 public:
  explicit UnitInnerProductSpace(std::size_t dim) : dim_(dim) {}
  std::size_t get_data_size() override { return dim_ * sizeof(float); }
  hnswlib::DISTFUNC<float> get_dist_func() override { return &simd::InnerProductDistance; }
  void* get_dist_func_param() override { return &dim_; }

 private:
  std::size_t dim_;
};

HnswIndex::HnswIndex(int dimension, const HnswParams& params, std::unique_ptr<UnitInnerProductSpace> space)
    : dim_(std::max(1, dimension)), params_(params), space_(std::move(space)) {
  params_.m = std::max<std::size_t>(2, params_.m);
  params_.ef_construction = std::max<std::size_t>(params_.m, params_.ef_construction);
}

HnswIndex::HnswIndex(int dimension, const HnswParams& params)
    : HnswIndex(dimension, params,
                std::make_unique<UnitInnerProductSpace>(static_cast<std::size_t>(std::max(1, dimension)))) {
  capacity_ = std::max<std::size_t>(16, params.initial_capacity);
  graph_ = std::make_unique<hnswlib::HierarchicalNSW<float>>(space_.get(), capacity_, params_.m,
                                                             params_.ef_construction);
  graph_->setEf(std::max<std::size_t>(1, params_.ef_search));
}

HnswIndex::~HnswIndex() = default;

Result<std::unique_ptr<HnswIndex>> HnswIndex::LoadGraph(const std::string& path, int dimension,
                                                        const HnswParams& params) {
  auto space = std::make_unique<UnitInnerProductSpace>(static_cast<std::size_t>(std::max(1, dimension)));
  std::unique_ptr<HnswIndex> index(new HnswIndex(dimension, params, std::move(space)));
  try {
    index->graph_ = std::make_unique<hnswlib::HierarchicalNSW<float>>(index->space_.get(), path);
  } catch (const std::exception& e) {
    return DataLoss("HNSW graph '" + path + "': " + e.what());
  }
  auto& g = *index->graph_;
  const std::size_t data_size = static_cast<std::size_t>(index->dim_) * sizeof(float);
  if (g.data_size_ != data_size || g.label_offset_ != g.offsetData_ + data_size ||
      g.size_data_per_element_ != g.label_offset_ + sizeof(hnswlib::labeltype) ||
      (g.cur_element_count > 0 && g.enterpoint_node_ >= g.cur_element_count)) {
    return FailedPrecondition("HNSW graph '" + path + "' does not hold " + std::to_string(index->dim_) +
                              "-d vectors");
  }
  // hnswlib's loading constructor leaves num_deleted_ uninitialised before
  // counting into it: recount.
  g.num_deleted_ = 0;
  for (std::size_t i = 0; i < g.cur_element_count; ++i) {
    const auto label = static_cast<std::int64_t>(g.getExternalLabel(static_cast<hnswlib::tableint>(i)));
    if (g.isMarkedDeleted(static_cast<hnswlib::tableint>(i))) {
      ++g.num_deleted_;
      index->deleted_.insert(label);
    } else {
      index->live_.insert(label);
    }
  }
  index->capacity_ = g.max_elements_;
  index->slots_used_ = g.cur_element_count;
  g.setEf(std::max<std::size_t>(1, index->params_.ef_search));
  return index;
}

Status HnswIndex::SaveGraph(const std::string& path) const {
  try {
    graph_->saveIndex(path);
  } catch (const std::exception& e) {
    return Internal("cannot write HNSW graph '" + path + "': " + e.what());
  }
  return Status::Ok();
}

std::size_t HnswIndex::graph_m() const {
  return graph_->M_;
}
std::size_t HnswIndex::graph_ef_construction() const {
  return graph_->ef_construction_;
}

Result<std::vector<float>> HnswIndex::StoredVector(std::int64_t label) const {
  if (live_.count(label) == 0) return NotFound("label " + std::to_string(label) + " is not in the index");
  try {
    return graph_->getDataByLabel<float>(static_cast<hnswlib::labeltype>(label));
  } catch (const std::exception& e) {
    return Internal(std::string("hnswlib getDataByLabel failed: ") + e.what());
  }
}

Status HnswIndex::ReserveFor(std::size_t new_slots) {
  if (slots_used_ + new_slots <= capacity_) return Status::Ok();
  std::size_t cap = std::max<std::size_t>(capacity_, 16);
  while (cap < slots_used_ + new_slots) cap *= 2;
  try {
    graph_->resizeIndex(cap);
  } catch (const std::exception& e) {
    return ResourceExhausted(std::string("hnswlib resizeIndex failed: ") + e.what());
  }
  capacity_ = cap;
  return Status::Ok();
}

Status HnswIndex::Add(std::int64_t label, std::span<const float> vector) {
  if (static_cast<int>(vector.size()) != dim_) {
    return InvalidArgument("vector has dimension " + std::to_string(vector.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  if (live_.count(label) != 0)
    return {StatusCode::kAlreadyExists, "label " + std::to_string(label) + " exists"};
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(vector, "vector"));
  const bool readd = deleted_.count(label) != 0;
  if (!readd) LOCOMEM_RETURN_IF_ERROR(ReserveFor(1));
  try {
    // Re-adding a removed label: hnswlib unmarks and updates the slot in place.
    graph_->addPoint(unit.data(), static_cast<hnswlib::labeltype>(label));
  } catch (const std::exception& e) {
    return Internal(std::string("hnswlib addPoint failed: ") + e.what());
  }
  if (readd) {
    deleted_.erase(label);
  } else {
    ++slots_used_;
  }
  live_.insert(label);
  return Status::Ok();
}

Status HnswIndex::AddMany(std::span<const std::int64_t> labels, std::span<const std::vector<float>> vectors,
                          int threads) {
  if (labels.size() != vectors.size()) return InvalidArgument("AddMany: labels and vectors differ in count");
  // Validate and normalise everything first; new labels only (re-adds and
  // duplicates take the sequential path).
  std::vector<std::vector<float>> units(labels.size());
  std::unordered_set<std::int64_t> seen;
  bool simple = threads > 1;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (static_cast<int>(vectors[i].size()) != dim_) {
      return InvalidArgument("vector has dimension " + std::to_string(vectors[i].size()) +
                             ", index expects " + std::to_string(dim_));
    }
    LOCOMEM_ASSIGN_OR_RETURN(units[i], NormalizeL2(vectors[i], "vector"));
    if (live_.count(labels[i]) != 0 || deleted_.count(labels[i]) != 0 || !seen.insert(labels[i]).second)
      simple = false;
  }
  if (!simple) return VectorIndex::AddMany(labels, vectors, threads);
  LOCOMEM_RETURN_IF_ERROR(ReserveFor(labels.size()));
  // hnswlib's addPoint may be called concurrently for distinct new labels
  // once the capacity is reserved (per-node link locks), except for one
  // unguarded draw from the graph's level RNG (getRandomLevel): a benign race
  // that TSan reports and scripts/sanitizers/tsan.supp names.
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::string error;
  std::mutex error_mu;
  auto worker = [&] {
    for (std::size_t i = next++; i < labels.size() && !failed; i = next++) {
      try {
        graph_->addPoint(units[i].data(), static_cast<hnswlib::labeltype>(labels[i]));
      } catch (const std::exception& e) {
        std::lock_guard lock(error_mu);
        failed = true;
        error = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failed) {
    // Which points made it in is not tracked per thread: recount from the graph.
    live_.clear();
    for (std::size_t i = 0; i < graph_->cur_element_count; ++i) {
      const auto id = static_cast<hnswlib::tableint>(i);
      if (!graph_->isMarkedDeleted(id)) live_.insert(static_cast<std::int64_t>(graph_->getExternalLabel(id)));
    }
    slots_used_ = graph_->cur_element_count;
    return Internal("hnswlib addPoint failed: " + error);
  }
  slots_used_ += labels.size();
  live_.insert(labels.begin(), labels.end());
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
