// HNSW graph persistence beside the LTM database (ltm_store.h): a graph
// written at Close is read back at Open; a missing, corrupt, foreign or
// stale graph is rebuilt or repaired; results always equal a store rebuilt
// from SQLite. Also: group commit of concurrent adds.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "locomem/memory/ltm_store.h"
#include "test_util.h"

namespace locomem::memory {
namespace {

using testing::MakeEvent;
using testing::RandomVector;
using testing::TempDir;

constexpr int kDim = 32;
constexpr const char* kNs = "site";

LtmConfig Hnsw() {
  LtmConfig cfg;
  cfg.index = IndexKind::kHnsw;
  cfg.build_threads = 2;
  return cfg;
}

void AddRandom(LtmStore& store, std::mt19937& rng, int count, double t0 = 0.0) {
  std::vector<LtmEvent> batch;
  for (int i = 0; i < count; ++i)
    batch.push_back(
        MakeEvent(kNs, RandomVector(rng, kDim), RandomVector(rng, kDim), Mode::kLevelGround, t0 + i));
  ASSERT_TRUE(store.AddBatch(batch).ok());
}

std::vector<LtmQuery> Queries(int count) {
  std::mt19937 rng(321);
  std::vector<LtmQuery> out;
  for (int i = 0; i < count; ++i) {
    LtmQuery q;
    q.ns = kNs;
    q.text_embedding = RandomVector(rng, kDim);
    q.image_embedding = RandomVector(rng, kDim);
    q.discrepancy = 0.3;
    q.reinforce = false;
    out.push_back(std::move(q));
  }
  return out;
}

std::vector<std::vector<std::string>> Answers(LtmStore& store) {
  std::vector<std::vector<std::string>> out;
  for (const auto& q : Queries(20)) {
    auto hits = store.Query(q);
    EXPECT_TRUE(hits.ok()) << hits.status().ToString();
    std::vector<std::string> ids;
    if (hits.ok()) {
      for (const auto& h : *hits) ids.push_back(h.event.id);
    }
    out.push_back(ids);
  }
  return out;
}

const LtmStore::GraphLoad* Load(const LtmStore& store, const std::string& collection) {
  for (const auto& g : store.graph_loads()) {
    if (g.ns == kNs && g.collection == collection) return &g;
  }
  return nullptr;
}

std::filesystem::path GraphFile(const std::string& db, const std::string& ext) {
  for (const auto& f : std::filesystem::directory_iterator(db + ".hnsw")) {
    const auto name = f.path().filename().string();
    if (name.find("-text.") != std::string::npos && f.path().extension() == ext) return f.path();
  }
  return {};
}

TEST(LtmPersistenceTest, GraphIsWrittenAtCloseAndReadBack) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  std::mt19937 rng(1);
  std::vector<std::vector<std::string>> before;
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    AddRandom(**store, rng, 300);
    before = Answers(**store);
    ASSERT_TRUE((*store)->Close().ok());
  }
  ASSERT_FALSE(GraphFile(path, ".graph").empty());
  auto store = LtmStore::Open(path, Hnsw());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  for (const char* c : {"text", "image"}) {
    const auto* g = Load(**store, c);
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->outcome, "loaded") << g->reason;
    EXPECT_EQ(g->added, 0U);
  }
  EXPECT_EQ(Answers(**store), before);  // the same graph: identical answers
}

TEST(LtmPersistenceTest, StaleGraphIsRepairedAndMatchesAFreshBuild) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  std::mt19937 rng(2);
  std::string deleted_id;
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok());
    AddRandom(**store, rng, 200);
    ASSERT_TRUE((*store)->Close().ok());  // graph covers 200 events
  }
  {
    // Changes the graph files never see: persistence off, as after a kill -9.
    LtmConfig cfg = Hnsw();
    cfg.persist_hnsw = false;
    auto store = LtmStore::Open(path, cfg);
    ASSERT_TRUE(store.ok());
    AddRandom(**store, rng, 40, 1000.0);
    auto hits = (*store)->Query(Queries(1)[0]);
    ASSERT_TRUE(hits.ok() && !hits->empty());
    deleted_id = (*hits)[0].event.id;
    ASSERT_TRUE((*store)->Delete(deleted_id).ok());
  }
  auto store = LtmStore::Open(path, Hnsw());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  const auto* g = Load(**store, "text");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->outcome, "repaired") << g->reason;
  EXPECT_EQ(g->added, 40U);
  EXPECT_EQ(g->removed, 1U);
  // Same answers as the exact index on the same database (small store:
  // HNSW with ef_search 96 is exact on 239 points).
  LtmConfig exact;
  exact.index = IndexKind::kExact;
  const auto repaired = Answers(**store);
  ASSERT_TRUE((*store)->Close().ok());
  auto oracle = LtmStore::Open(path, exact);
  ASSERT_TRUE(oracle.ok());
  EXPECT_EQ(repaired, Answers(**oracle));
  for (const auto& ids : repaired) {
    for (const auto& id : ids) EXPECT_NE(id, deleted_id);
  }
}

TEST(LtmPersistenceTest, MissingCorruptOrForeignGraphIsRebuilt) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  std::mt19937 rng(3);
  std::vector<std::vector<std::string>> truth;
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok());
    AddRandom(**store, rng, 150);
    truth = Answers(**store);
  }
  // 1. Corrupt: flip a byte in the middle of the text graph.
  {
    const auto graph = GraphFile(path, ".graph");
    ASSERT_FALSE(graph.empty());
    std::fstream f(graph, std::ios::in | std::ios::out | std::ios::binary);
    const auto middle = static_cast<std::streamoff>(std::filesystem::file_size(graph) / 2);
    f.seekg(middle);
    const char byte = static_cast<char>(f.get());
    f.seekp(middle);
    f.put(static_cast<char>(byte ^ 0x5a));
  }
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    const auto* g = Load(**store, "text");
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->outcome, "built");
    EXPECT_NE(g->reason.find("checksum"), std::string::npos) << g->reason;
    EXPECT_EQ(Load(**store, "image")->outcome, "loaded");
    EXPECT_EQ(Answers(**store), truth);
  }
  // 2. Truncated meta file.
  {
    const auto meta = GraphFile(path, ".meta");
    std::filesystem::resize_file(meta, 10);
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok());
    EXPECT_EQ(Load(**store, "text")->outcome, "built");
    EXPECT_EQ(Answers(**store), truth);
  }
  // 3. Missing directory.
  std::filesystem::remove_all(path + ".hnsw");
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok());
    EXPECT_EQ(Load(**store, "text")->outcome, "built");
    EXPECT_EQ(Answers(**store), truth);
  }
  // 4. Foreign: the graphs of another database with the same row numbers.
  const std::string other = dir.File("other.db");
  {
    std::mt19937 other_rng(99);
    auto store = LtmStore::Open(other, Hnsw());
    ASSERT_TRUE(store.ok());
    AddRandom(**store, other_rng, 150);
  }
  std::filesystem::remove_all(path + ".hnsw");
  std::filesystem::copy(other + ".hnsw", path + ".hnsw");
  {
    auto store = LtmStore::Open(path, Hnsw());
    ASSERT_TRUE(store.ok());
    const auto* g = Load(**store, "text");
    EXPECT_EQ(g->outcome, "built");
    EXPECT_NE(g->reason.find("differ"), std::string::npos) << g->reason;
    EXPECT_EQ(Answers(**store), truth);
  }
  // 5. Other build parameters.
  {
    LtmConfig cfg = Hnsw();
    cfg.hnsw.m = 8;
    auto store = LtmStore::Open(path, cfg);
    ASSERT_TRUE(store.ok());
    const auto* g = Load(**store, "text");
    EXPECT_EQ(g->outcome, "built");
    EXPECT_NE(g->reason.find("m=16"), std::string::npos) << g->reason;
  }
}

TEST(LtmPersistenceTest, ConcurrentAddsAreAllCommittedAndFailIndependently) {
  TempDir dir;
  const std::string path = dir.File("ltm.db");
  auto store = LtmStore::Open(path);
  ASSERT_TRUE(store.ok());
  constexpr int kThreads = 8;
  constexpr int kPerThread = 25;
  std::atomic<int> ok{0}, duplicates{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      for (int i = 0; i < kPerThread; ++i) {
        auto e = MakeEvent(kNs, RandomVector(rng, kDim), RandomVector(rng, kDim), Mode::kLevelGround, i);
        // Every thread also tries one id that all threads share: exactly one wins.
        e.id = i == 0 ? "shared-id" : "t" + std::to_string(t) + "-" + std::to_string(i);
        auto r = (*store)->Add(e);
        if (r.ok()) {
          ++ok;
        } else if (r.status().code() == StatusCode::kAlreadyExists) {
          ++duplicates;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), kThreads * (kPerThread - 1) + 1);
  EXPECT_EQ(duplicates.load(), kThreads - 1);
  ASSERT_TRUE((*store)->Close().ok());
  auto reopened = LtmStore::Open(path);
  ASSERT_TRUE(reopened.ok());
  auto stats = (*reopened)->Stats(kNs);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ((*stats)[0].events, kThreads * (kPerThread - 1) + 1);
  EXPECT_TRUE((*reopened)->Get("shared-id").ok());
}

}  // namespace
}  // namespace locomem::memory
