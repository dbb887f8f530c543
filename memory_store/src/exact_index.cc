#include "exact_index.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>

#include "simd_dot.h"

namespace locomem::memory {
namespace {

// Absolute slack added to the quantisation error bound: covers float
// rounding in the approximate scores and in the float dot products (both are
// sums of at most 65536 terms of unit vectors, errors ~1e-6).
constexpr float kBoundSlack = 1e-4F;

/// Symmetric int8 quantisation with one scale per vector: x ~ scale * code,
/// |x_i - scale * code_i| <= scale / 2. Returns the scale; writes `out`.
float Quantize(const float* x, std::size_t n, std::int8_t* out) {
  float max_abs = 0.0F;
  for (std::size_t i = 0; i < n; ++i) max_abs = std::max(max_abs, std::fabs(x[i]));
  if (max_abs == 0.0F) {
    std::fill_n(out, n, static_cast<std::int8_t>(0));
    return 0.0F;
  }
  const float scale = max_abs / 127.0F;
  const float inv = 1.0F / scale;
  for (std::size_t i = 0; i < n; ++i) {
    const float q = std::nearbyint(x[i] * inv);
    out[i] = static_cast<std::int8_t>(std::clamp(q, -127.0F, 127.0F));
  }
  return scale;
}

bool Better(const IndexHit& a, const IndexHit& b) {
  return a.similarity != b.similarity ? a.similarity > b.similarity : a.label < b.label;
}

}  // namespace

ExactIndex::ExactIndex(int dimension)
    : dim_(std::max(1, dimension)),
      block_rows_(std::clamp<std::size_t>(
          (std::size_t{1} << 20) / (sizeof(float) * static_cast<std::size_t>(dim_)), 1, kMaxBlockRows)) {}

float* ExactIndex::FloatRow(std::size_t row) const {
  return blocks_[row / block_rows_].data.get() + (row % block_rows_) * static_cast<std::size_t>(dim_);
}

std::int8_t* ExactIndex::CodeRow(std::size_t row) const {
  return blocks_[row / block_rows_].codes.get() + (row % block_rows_) * static_cast<std::size_t>(dim_);
}

Status ExactIndex::Add(std::int64_t label, std::span<const float> vector) {
  if (static_cast<int>(vector.size()) != dim_) {
    return InvalidArgument("vector has dimension " + std::to_string(vector.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  if (rows_.count(label) != 0)
    return {StatusCode::kAlreadyExists, "label " + std::to_string(label) + " exists"};
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(vector, "vector"));
  const auto d = static_cast<std::size_t>(dim_);
  const std::size_t row = labels_.size();
  if (row / block_rows_ >= blocks_.size()) {
    // Uninitialised: pages fault in as rows are written, not all at once here.
    blocks_.push_back({std::make_unique_for_overwrite<float[]>(block_rows_ * d),
                       std::make_unique_for_overwrite<std::int8_t[]>(block_rows_ * d)});
  }
  rows_[label] = row;
  labels_.push_back(label);
  std::copy(unit.begin(), unit.end(), FloatRow(row));
  std::int8_t* code = CodeRow(row);
  const float scale = Quantize(unit.data(), d, code);
  scales_.push_back(scale);
  float l1 = 0.0F;
  for (std::size_t i = 0; i < d; ++i) l1 += std::fabs(static_cast<float>(code[i]));
  l1_.push_back(l1 * scale);
  return Status::Ok();
}

Status ExactIndex::Remove(std::int64_t label) {
  auto it = rows_.find(label);
  if (it == rows_.end()) return NotFound("label " + std::to_string(label) + " is not in the index");
  const std::size_t row = it->second;
  const std::size_t last = labels_.size() - 1;
  const auto d = static_cast<std::size_t>(dim_);
  if (row != last) {
    std::copy_n(FloatRow(last), d, FloatRow(row));
    std::copy_n(CodeRow(last), d, CodeRow(row));
    scales_[row] = scales_[last];
    l1_[row] = l1_[last];
    labels_[row] = labels_[last];
    rows_[labels_[row]] = row;
  }
  labels_.pop_back();
  if (last % block_rows_ == 0) blocks_.pop_back();  // the removed row was the last block's only one
  scales_.pop_back();
  l1_.pop_back();
  rows_.erase(label);
  return Status::Ok();
}

Result<std::vector<IndexHit>> ExactIndex::Search(std::span<const float> query, std::size_t k) const {
  if (static_cast<int>(query.size()) != dim_) {
    return InvalidArgument("query has dimension " + std::to_string(query.size()) + ", index expects " +
                           std::to_string(dim_));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto unit, NormalizeL2(query, "query"));
  if (labels_.empty() || k == 0) return std::vector<IndexHit>{};
  if (labels_.size() < kQuantizedMinRows) return SearchFloat(unit, k);
  return SearchQuantized(unit, k);
}

std::vector<IndexHit> ExactIndex::SearchFloat(const std::vector<float>& unit, std::size_t k) const {
  const std::size_t n = labels_.size();
  const auto d = static_cast<std::size_t>(dim_);
  std::vector<IndexHit> hits(n);
  for (std::size_t r = 0; r < n; ++r) hits[r] = {labels_[r], simd::DotF32(FloatRow(r), unit.data(), d)};
  const std::size_t top = std::min(k, n);
  std::partial_sort(hits.begin(), hits.begin() + static_cast<std::ptrdiff_t>(top), hits.end(), Better);
  hits.resize(top);
  return hits;
}

std::vector<IndexHit> ExactIndex::SearchQuantized(const std::vector<float>& unit, std::size_t k) const {
  const std::size_t n = labels_.size();
  const auto d = static_cast<std::size_t>(dim_);
  k = std::min(k, n);

  // 1. Approximate scores from the int8 codes.
  std::vector<std::int8_t> qcode(d);
  const float qscale = Quantize(unit.data(), d, qcode.data());
  float q_l1 = 0.0F;
  for (float x : unit) q_l1 += std::fabs(x);
  std::vector<std::int32_t> dots(n);
  for (std::size_t b = 0; b * block_rows_ < n; ++b) {
    const std::size_t first = b * block_rows_;
    simd::DotI8Rows(blocks_[b].codes.get(), std::min(block_rows_, n - first), d, qcode.data(),
                    dots.data() + first);
  }
  std::vector<float> approx(n);
  for (std::size_t r = 0; r < n; ++r) approx[r] = scales_[r] * qscale * static_cast<float>(dots[r]);

  // Error bound of a_r: with x = x^ + dx (|dx_i| <= s_r/2) and q = q^ + dq
  // (|dq_i| <= s_q/2), <q,x> - <q^,x^> = <q,dx> + <dq,x^>, so
  // |<q,x> - a_r| <= ||q||_1 s_r/2 + ||x^||_1 s_q/2.
  auto bound = [&](std::size_t r) { return 0.5F * (q_l1 * scales_[r] + qscale * l1_[r]) + kBoundSlack; };

  // 2. Exact scores of the best C approximate rows.
  const std::size_t c = std::min(n, std::max<std::size_t>(4 * k, 64));
  std::vector<std::uint32_t> order(n);
  for (std::size_t r = 0; r < n; ++r) order[r] = static_cast<std::uint32_t>(r);
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(c - 1), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return approx[a] > approx[b]; });
  std::vector<char> scored(n, 0);
  // Min-heap (worst on top) of the best k exact hits so far.
  auto worse_on_top = [](const IndexHit& a, const IndexHit& b) { return Better(a, b); };
  std::priority_queue<IndexHit, std::vector<IndexHit>, decltype(worse_on_top)> best(worse_on_top);
  auto score = [&](std::size_t r) {
    scored[r] = 1;
    const IndexHit hit{labels_[r], simd::DotF32(FloatRow(r), unit.data(), d)};
    if (best.size() < k) {
      best.push(hit);
    } else if (Better(hit, best.top())) {
      best.pop();
      best.push(hit);
    }
  };
  for (std::size_t i = 0; i < c; ++i) score(order[i]);

  // 3. Every other row that could still beat the k-th best exact score.
  for (std::size_t r = 0; r < n; ++r) {
    if (scored[r] != 0) continue;
    if (best.size() < k || approx[r] + bound(r) >= best.top().similarity) score(r);
  }

  std::vector<IndexHit> hits(best.size());
  for (std::size_t i = hits.size(); i > 0; --i) {
    hits[i - 1] = best.top();
    best.pop();
  }
  return hits;
}

}  // namespace locomem::memory
