// Exact index as the oracle for HNSW: recall@15 on 10k random 768-d vectors.
#include "locomem/memory/vector_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_set>

#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::Axis;
using testing::RandomVector;

TEST(VectorIndexTest, ExactIndexAddRemoveSearch) {
  auto index = MakeVectorIndex(IndexKind::kExact, 4);
  ASSERT_TRUE(index->Add(1, Axis(4, 0)).ok());
  ASSERT_TRUE(index->Add(2, std::vector<float>{3.0F, 4.0F, 0.0F, 0.0F}).ok());  // normalised by the index
  ASSERT_TRUE(index->Add(3, Axis(4, 1)).ok());
  EXPECT_EQ(index->Add(3, Axis(4, 2)).code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(index->Add(4, Axis(5, 0)).code(), StatusCode::kInvalidArgument);
  auto hits = index->Search(Axis(4, 0), 2);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 2U);
  EXPECT_EQ((*hits)[0].label, 1);
  EXPECT_NEAR((*hits)[0].similarity, 1.0, 1e-6);
  EXPECT_EQ((*hits)[1].label, 2);
  EXPECT_NEAR((*hits)[1].similarity, 0.6, 1e-6);
  ASSERT_TRUE(index->Remove(1).ok());
  EXPECT_EQ(index->Remove(1).code(), StatusCode::kNotFound);
  hits = index->Search(Axis(4, 0), 5);
  ASSERT_TRUE(hits.ok());
  ASSERT_EQ(hits->size(), 2U);
  EXPECT_EQ((*hits)[0].label, 2);
  EXPECT_EQ(index->Search(std::vector<float>(4, 0.0F), 1).status().code(), StatusCode::kInvalidArgument);
}

TEST(VectorIndexTest, HnswIndexRemoveAndReadd) {
  auto index = MakeVectorIndex(IndexKind::kHnsw, 4);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(index->Add(i, Axis(4, i)).ok());
  ASSERT_TRUE(index->Remove(0).ok());
  auto hits = index->Search(Axis(4, 0), 4);
  ASSERT_TRUE(hits.ok());
  EXPECT_EQ(hits->size(), 3U);
  for (const auto& h : *hits) EXPECT_NE(h.label, 0);
  ASSERT_TRUE(index->Add(0, Axis(4, 0)).ok());
  hits = index->Search(Axis(4, 0), 1);
  ASSERT_TRUE(hits.ok());
  EXPECT_EQ((*hits)[0].label, 0);
  EXPECT_EQ(index->size(), 4U);
}

// Embeddings are not isotropic noise: events of one kind cluster. The
// vectors here are random draws around 100 random centres with noise larger
// than the centre (same-cluster cosine ~0.3). On i.i.d. isotropic Gaussian
// vectors every point is nearly equidistant from every query and HNSW needs
// ef_search ~800 for this recall (docs/MEMORY.md), slower than exact search.
std::vector<float> ClusteredVector(std::mt19937& rng, const std::vector<std::vector<float>>& centres) {
  std::normal_distribution<float> noise(0.0F, 1.5F);
  std::vector<float> v = centres[rng() % centres.size()];
  for (auto& x : v) x += noise(rng);
  return v;
}

TEST(VectorIndexTest, HnswRecallAt15AgainstExactOracle) {
  constexpr int kDim = 768;
  constexpr int kCount = 10000;
  constexpr int kQueries = 100;
  constexpr std::size_t kK = 15;
  std::mt19937 rng(7);
  std::vector<std::vector<float>> centres;
  for (int c = 0; c < 100; ++c) centres.push_back(RandomVector(rng, kDim));
  auto exact = MakeVectorIndex(IndexKind::kExact, kDim);
  auto hnsw = MakeVectorIndex(IndexKind::kHnsw, kDim, HnswParams{});
  for (int i = 0; i < kCount; ++i) {
    auto v = ClusteredVector(rng, centres);
    ASSERT_TRUE(exact->Add(i, v).ok());
    ASSERT_TRUE(hnsw->Add(i, v).ok());
  }
  std::size_t found = 0;
  for (int q = 0; q < kQueries; ++q) {
    auto v = ClusteredVector(rng, centres);
    auto truth = exact->Search(v, kK);
    auto approx = hnsw->Search(v, kK);
    ASSERT_TRUE(truth.ok());
    ASSERT_TRUE(approx.ok());
    std::unordered_set<std::int64_t> want;
    for (const auto& h : *truth) want.insert(h.label);
    for (const auto& h : *approx) found += want.count(h.label);
  }
  const double recall = static_cast<double>(found) / (kQueries * kK);
  RecordProperty("recall_at_15", std::to_string(recall));
  std::printf("HNSW recall@15 = %.4f (M=%zu, ef_construction=%zu, ef_search=%zu)\n", recall, HnswParams{}.m,
              HnswParams{}.ef_construction, HnswParams{}.ef_search);
  EXPECT_GE(recall, 0.95);
}

}  // namespace
}  // namespace locomem::memory

namespace locomem::memory {
namespace {

// The exact index pre-scans int8 codes and re-scores in float (exact_index.h):
// it must return exactly what a double-precision brute force returns, on
// isotropic, clustered and near-duplicate vectors, after removals too.
TEST(VectorIndexTest, ExactIndexEqualsBruteForceAboveTheQuantisedThreshold) {
  constexpr int kDim = 96;
  constexpr int kCount = 3000;
  std::mt19937 rng(11);
  std::vector<std::vector<float>> centres;
  for (int c = 0; c < 20; ++c) centres.push_back(RandomVector(rng, kDim));
  std::vector<std::vector<double>> units;
  auto index = MakeVectorIndex(IndexKind::kExact, kDim);
  for (int i = 0; i < kCount; ++i) {
    std::vector<float> v = i % 3 == 0   ? RandomVector(rng, kDim)
                           : i % 3 == 1 ? ClusteredVector(rng, centres)
                                        : centres[static_cast<std::size_t>(i) % centres.size()];
    if (i % 3 == 2)
      v[static_cast<std::size_t>(i) % kDim] += 1e-3F * static_cast<float>(i % 7);  // near-duplicates
    ASSERT_TRUE(index->Add(i, v).ok());
    double norm = 0;
    for (float x : v) norm += static_cast<double>(x) * x;
    std::vector<double> u;
    for (float x : v) u.push_back(x / std::sqrt(norm));
    units.push_back(u);
  }
  std::unordered_set<std::int64_t> removed;
  for (int i = 0; i < kCount; i += 10) {
    ASSERT_TRUE(index->Remove(i).ok());
    removed.insert(i);
  }
  for (int q = 0; q < 60; ++q) {
    const auto query = q % 2 == 0 ? RandomVector(rng, kDim) : ClusteredVector(rng, centres);
    double qn = 0;
    for (float x : query) qn += static_cast<double>(x) * x;
    std::vector<std::pair<double, std::int64_t>> truth;
    for (int i = 0; i < kCount; ++i) {
      if (removed.count(i) != 0) continue;
      double dot = 0;
      for (int j = 0; j < kDim; ++j)
        dot += units[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] *
               query[static_cast<std::size_t>(j)];
      truth.emplace_back(dot / std::sqrt(qn), i);
    }
    std::sort(truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t k : {1U, 5U, 15U, 100U}) {
      auto hits = index->Search(query, k);
      ASSERT_TRUE(hits.ok());
      ASSERT_EQ(hits->size(), k);
      for (std::size_t i = 0; i < k; ++i) {
        // Same similarity (float rounding) at every rank; same label unless
        // two candidates tie within that rounding.
        EXPECT_NEAR((*hits)[i].similarity, truth[i].first, 1e-5) << "query " << q << " rank " << i;
        if (std::fabs(truth[i].first - truth[i + 1].first) > 1e-5 &&
            (i == 0 || std::fabs(truth[i].first - truth[i - 1].first) > 1e-5)) {
          EXPECT_EQ((*hits)[i].label, truth[i].second) << "query " << q << " rank " << i;
        }
      }
    }
  }
}

TEST(VectorIndexTest, ExactIndexShrinksAndRegrowsAcrossStorageBlocks) {
  // Rows live in blocks (1024 rows at this small dimension): grow past two block boundaries, remove rows
  // (moving rows across blocks) until the last blocks are empty and freed,
  // then grow again; every search must equal a brute-force scan.
  constexpr int kDim = 16;
  std::mt19937 rng(5);
  auto index = MakeVectorIndex(IndexKind::kExact, kDim);
  std::map<std::int64_t, std::vector<float>> live;
  auto check = [&](const char* when) {
    ASSERT_EQ(index->size(), live.size()) << when;
    for (int q = 0; q < 5; ++q) {
      const auto query = RandomVector(rng, kDim);
      std::vector<std::pair<double, std::int64_t>> truth;
      for (const auto& [label, v] : live) {
        double dot = 0, vn = 0, qn = 0;
        for (int j = 0; j < kDim; ++j) {
          dot += static_cast<double>(v[j]) * query[j];
          vn += static_cast<double>(v[j]) * v[j];
          qn += static_cast<double>(query[j]) * query[j];
        }
        truth.emplace_back(dot / std::sqrt(vn * qn), label);
      }
      std::sort(truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      auto hits = index->Search(query, 10);
      ASSERT_TRUE(hits.ok()) << when;
      ASSERT_EQ(hits->size(), std::min<std::size_t>(10, live.size())) << when;
      for (std::size_t i = 0; i < hits->size(); ++i)
        EXPECT_NEAR((*hits)[i].similarity, truth[i].first, 1e-5) << when << " rank " << i;
    }
  };
  std::int64_t next = 0;
  auto add = [&](int n) {
    for (int i = 0; i < n; ++i) {
      auto v = RandomVector(rng, kDim);
      ASSERT_TRUE(index->Add(next, v).ok());
      live[next++] = v;
    }
  };
  add(2100);  // three blocks
  check("after growing to 2100");
  // Remove from the front: each removal moves the last row into the hole.
  while (live.size() > 1000) {
    ASSERT_TRUE(index->Remove(live.begin()->first).ok());
    live.erase(live.begin());
  }
  check("after shrinking to 1000 (one block)");
  add(1500);  // blocks allocated again
  check("after growing again to 2500");
  while (!live.empty()) {
    ASSERT_TRUE(index->Remove(live.rbegin()->first).ok());
    live.erase(std::prev(live.end()));
  }
  EXPECT_EQ(index->size(), 0U);
  add(3);
  check("after emptying and adding 3");
}

}  // namespace
}  // namespace locomem::memory
