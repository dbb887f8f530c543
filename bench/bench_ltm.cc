// Long-term memory: durable adds (single and batched, fsync'ed WAL) and
// retrieval at 1k / 10k / 100k events per namespace for the exact and the
// HNSW index, with recall@5 of HNSW against exact as a counter.
//
// Two levels are measured:
//   - Index/Search: the VectorIndex alone (k = 15 = the 3k candidates a
//     retrieval asks each collection for);
//   - Store/Query: LtmStore::Query (two searches, union, composite ranking)
//     on a SQLite fixture, reinforce = false so the fixture stays unchanged.
// The p50/p90/p99 counters are thread CPU time per query (robust on a shared
// machine); Google Benchmark's Time column is the mean wall time.
// Two vector sets: "random" (i.i.d. isotropic unit vectors: no neighbourhood
// structure at all, the worst case for HNSW) and "clustered"
// (bench::ClusteredUnits: 1 cluster per 500 events, same-cluster cosine
// ~0.4, i.e. events resemble earlier events of their kind, as embeddings of
// real events do). The store fixtures are clustered.
// Sizes: LOCOMEM_BENCH_LTM_SIZES (comma list, default "1000,10000"); 100000
// builds take minutes, so scripts/bench.sh adds it explicitly. Store
// fixtures are cached in CacheDir()/ltm-clustered-<N>.db (their HNSW graphs
// persist beside them, so only the first run builds them).
// Store/PlaceRecall is the per-event place recall (frame sets re-ranked) on
// CacheDir()/ltm-places-<N>.db, whose events carry nine-frame sets.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "bench_support.h"
#include "locomem/memory/frame_codes.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/memory/vector_index.h"

namespace {

using namespace locomem;
using Clock = std::chrono::steady_clock;

constexpr int kDim = 768;
constexpr const char* kNs = "site";
constexpr int kRecallQueries = 200;

std::vector<long> Sizes() {
  const char* env = std::getenv("LOCOMEM_BENCH_LTM_SIZES");
  std::vector<long> out;
  std::stringstream in(env != nullptr && *env != '\0' ? env : "1000,10000");
  std::string item;
  while (std::getline(in, item, ',')) {
    if (const long v = std::strtol(item.c_str(), nullptr, 10); v > 0) out.push_back(v);
  }
  return out;
}

// ---------------------------------------------------------------- durable adds

void BM_LtmAdd(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const bool full_sync = state.range(1) != 0;
  const auto dir = bench::FreshTempDir("ltm-add");
  memory::LtmConfig cfg;
  cfg.sync = full_sync ? memory::SyncMode::kFull : memory::SyncMode::kNormal;
  auto store = memory::LtmStore::Open((dir / "ltm.db").string(), cfg);
  if (!store.ok()) {
    state.SkipWithError(store.status().ToString().c_str());
    return;
  }
  std::mt19937_64 rng(11);
  // Pre-generated events so the timing is the store's work only.
  std::vector<LtmEvent> pool;
  for (int i = 0; i < 256; ++i) pool.push_back(bench::RandomLtmEvent(rng, kDim, kNs, i));
  std::int64_t added = 0;
  double t = 1000.0;
  for (auto _ : state) {
    if (batch == 1) {
      LtmEvent e = pool[static_cast<std::size_t>(added) % pool.size()];
      e.timestamp = t++;
      auto id = (*store)->Add(e);
      if (!id.ok()) {
        state.SkipWithError(id.status().ToString().c_str());
        break;
      }
    } else {
      state.PauseTiming();
      std::vector<LtmEvent> events;
      for (std::size_t i = 0; i < batch; ++i) {
        events.push_back(pool[(static_cast<std::size_t>(added) + i) % pool.size()]);
        events.back().timestamp = t++;
      }
      state.ResumeTiming();
      auto ids = (*store)->AddBatch(events);
      if (!ids.ok()) {
        state.SkipWithError(ids.status().ToString().c_str());
        break;
      }
    }
    added += static_cast<std::int64_t>(batch);
  }
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(added), benchmark::Counter::kIsRate);
  store->reset();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LtmAdd)
    ->ArgNames({"batch", "fsync"})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({100, 1})
    ->Args({1000, 1})
    ->Args({1000, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Concurrent single-event adds (one event per call, as the prediction
// service stores them): group commit writes whatever queued during the
// previous fsync in one transaction.
void BM_LtmAddConcurrent(benchmark::State& state) {
  const auto threads = static_cast<int>(state.range(0));
  const bool full_sync = state.range(1) != 0;
  constexpr int kPerThread = 100;
  const auto dir = bench::FreshTempDir("ltm-add-concurrent");
  memory::LtmConfig cfg;
  cfg.sync = full_sync ? memory::SyncMode::kFull : memory::SyncMode::kNormal;
  auto store = memory::LtmStore::Open((dir / "ltm.db").string(), cfg);
  if (!store.ok()) {
    state.SkipWithError(store.status().ToString().c_str());
    return;
  }
  std::mt19937_64 rng(12);
  std::vector<LtmEvent> pool;
  for (int i = 0; i < 256; ++i) pool.push_back(bench::RandomLtmEvent(rng, kDim, kNs, i));
  std::atomic<std::int64_t> added{0};
  std::atomic<bool> failed{false};
  double seconds = 0;
  for (auto _ : state) {
    const auto t = Clock::now();
    std::vector<std::thread> pool_threads;
    for (int th = 0; th < threads; ++th) {
      pool_threads.emplace_back([&, th] {
        for (int i = 0; i < kPerThread; ++i) {
          LtmEvent e = pool[static_cast<std::size_t>(th * kPerThread + i) % pool.size()];
          e.timestamp = static_cast<double>(added.load());
          if (!(*store)->Add(e).ok()) failed = true;
          ++added;
        }
      });
    }
    for (auto& th : pool_threads) th.join();
    const double s = std::chrono::duration<double>(Clock::now() - t).count();
    seconds += s;
    state.SetIterationTime(s);
    if (failed) {
      state.SkipWithError("an add failed");
      break;
    }
  }
  state.counters["events_per_s"] = seconds > 0 ? static_cast<double>(added.load()) / seconds : 0.0;
  store->reset();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LtmAddConcurrent)
    ->ArgNames({"threads", "fsync"})
    ->Args({8, 1})
    ->Args({32, 1})
    ->Args({32, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime();

// ---------------------------------------------------------------- index level

struct IndexFixture {
  std::unique_ptr<memory::VectorIndex> exact;
  std::unique_ptr<memory::VectorIndex> hnsw;
  std::vector<std::vector<float>> queries;
  double hnsw_build_s = 0.0;
  double recall_at_5 = 0.0;
};

std::size_t ClustersFor(long n) {
  return static_cast<std::size_t>(std::max(10L, n / 500));
}

IndexFixture& Indexes(long n, bool clustered) {
  static std::map<std::pair<long, bool>, std::unique_ptr<IndexFixture>> cache;  // one build per process
  auto& slot = cache[{n, clustered}];
  if (slot) return *slot;
  slot = std::make_unique<IndexFixture>();
  auto& f = *slot;
  f.exact = memory::MakeVectorIndex(memory::IndexKind::kExact, kDim);
  f.hnsw = memory::MakeVectorIndex(memory::IndexKind::kHnsw, kDim);
  std::mt19937_64 rng(static_cast<std::uint64_t>(n));
  const bench::ClusteredUnits units(kDim, static_cast<int>(ClustersFor(n)), 17);
  auto draw = [&] {
    return clustered ? units.Draw(rng() % units.clusters(), rng) : bench::RandomUnit(kDim, rng);
  };
  std::vector<std::int64_t> labels;
  std::vector<std::vector<float>> vectors;
  for (long i = 0; i < n; ++i) {
    labels.push_back(i);
    vectors.push_back(draw());
    (void)f.exact->Add(i, vectors.back());
  }
  // Built as LtmStore::Open builds a graph: in parallel on every core.
  const auto t = Clock::now();
  (void)f.hnsw->AddMany(labels, vectors, static_cast<int>(std::max(1U, std::thread::hardware_concurrency())));
  f.hnsw_build_s = std::chrono::duration<double>(Clock::now() - t).count();
  for (int q = 0; q < kRecallQueries; ++q) f.queries.push_back(draw());
  double hits = 0;
  for (const auto& q : f.queries) {
    const auto truth = *f.exact->Search(q, 5);
    const auto approx = *f.hnsw->Search(q, 5);
    std::set<std::int64_t> want;
    for (const auto& h : truth) want.insert(h.label);
    for (const auto& h : approx) hits += want.contains(h.label) ? 1 : 0;
  }
  f.recall_at_5 = hits / (5.0 * kRecallQueries);
  return f;
}

void BM_IndexSearch(benchmark::State& state, memory::IndexKind kind, long n, bool clustered) {
  IndexFixture& f = Indexes(n, clustered);
  const memory::VectorIndex& index = kind == memory::IndexKind::kHnsw ? *f.hnsw : *f.exact;
  loadgen::Histogram us;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t = bench::ThreadCpuMicros();
    auto hits = index.Search(f.queries[i++ % f.queries.size()], 15);
    us.Record(bench::ThreadCpuMicros() - t);
    benchmark::DoNotOptimize(hits.ok());
  }
  bench::SetLatencyCounters(state, us);
  if (kind == memory::IndexKind::kHnsw) {
    state.counters["recall_at_5"] = f.recall_at_5;
    state.counters["build_s"] = f.hnsw_build_s;
  }
  state.counters["events"] = static_cast<double>(n);
}

// ---------------------------------------------------------------- store level

// An event whose two embeddings come from the same cluster index (an event
// kind determines both what is said and what is seen).
LtmEvent ClusteredEvent(std::mt19937_64& rng, const bench::ClusteredUnits& text,
                        const bench::ClusteredUnits& image, double timestamp) {
  LtmEvent e = bench::RandomLtmEvent(rng, 1, kNs, timestamp);
  const std::size_t c = rng() % text.clusters();
  e.text_embedding = text.Draw(c, rng);
  e.image_embedding = image.Draw(c, rng);
  return e;
}

struct Embeddings {
  bench::ClusteredUnits text;
  bench::ClusteredUnits image;
  explicit Embeddings(long n)
      : text(kDim, static_cast<int>(ClustersFor(n)), 101),
        image(kDim, static_cast<int>(ClustersFor(n)), 202) {}
};

/// Creates (once) CacheDir()/<name>-<n>.db holding the n events `make`
/// draws (in namespace kNs, batches of 1000); its HNSW graphs persist beside
/// it, so only the first run builds them.
Result<std::string> CachedStore(const std::string& name, long n, std::uint64_t seed,
                                const std::function<LtmEvent(std::mt19937_64&, long)>& make) {
  const auto path = bench::CacheDir() / (name + "-" + std::to_string(n) + ".db");
  const auto done = bench::CacheDir() / (name + "-" + std::to_string(n) + ".done");
  if (std::filesystem::exists(done)) return path.string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  std::filesystem::remove_all(path.string() + ".hnsw");
  memory::LtmConfig cfg;
  cfg.sync = memory::SyncMode::kNormal;
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto store, memory::LtmStore::Open(path.string(), cfg));
    std::mt19937_64 rng(seed);
    std::vector<LtmEvent> batch;
    for (long i = 0; i < n; ++i) {
      batch.push_back(make(rng, i));
      if (batch.size() == 1000 || i + 1 == n) {
        LOCOMEM_ASSIGN_OR_RETURN(auto ids, store->AddBatch(batch));
        batch.clear();
      }
    }
    LOCOMEM_RETURN_IF_ERROR(store->Close());
  }
  std::ofstream(done) << n << "\n";
  return path.string();
}

// CacheDir()/ltm-clustered-<n>.db with n clustered events.
Result<std::string> StoreFixture(long n) {
  const Embeddings emb(n);
  return CachedStore("ltm-clustered", n, static_cast<std::uint64_t>(n) * 7919,
                     [&](std::mt19937_64& rng, long i) {
                       return ClusteredEvent(rng, emb.text, emb.image, static_cast<double>(i));
                     });
}

struct StoreFixtureOpen {
  std::unique_ptr<memory::LtmStore> store;
  double open_s = 0.0;
  double graph_built = 0.0;  // 1 when Open built a graph, 0 when it read the persisted one
};

/// The fixture of `n` events opened with `kind`, kept open for the next
/// benchmark of that kind. A store locks its database file (one process per
/// database), so the store of the other kind on the same file is closed first.
StoreFixtureOpen& OpenStore(long n, memory::IndexKind kind) {
  static std::map<std::pair<long, int>, std::unique_ptr<StoreFixtureOpen>> cache;
  auto& slot = cache[{n, static_cast<int>(kind)}];
  if (slot) return *slot;
  for (auto& [key, other] : cache) {
    if (key.first == n && key.second != static_cast<int>(kind)) other.reset();
  }
  slot = std::make_unique<StoreFixtureOpen>();
  auto path = StoreFixture(n);
  if (!path.ok()) return *slot;
  memory::LtmConfig cfg;
  cfg.index = kind;
  const auto t = Clock::now();
  auto store = memory::LtmStore::Open(*path, cfg);
  slot->open_s = std::chrono::duration<double>(Clock::now() - t).count();
  if (store.ok()) {
    for (const auto& g : (*store)->graph_loads()) slot->graph_built += g.outcome == "built" ? 0.5 : 0.0;
    slot->store = std::move(*store);
  }
  return *slot;
}

LtmQuery QueryFor(std::mt19937_64& rng, const Embeddings& emb) {
  LtmQuery q;
  q.ns = kNs;
  const std::size_t c = rng() % emb.text.clusters();
  q.text_embedding = emb.text.Draw(c, rng);
  q.image_embedding = emb.image.Draw(c, rng);
  q.discrepancy = 0.3;
  q.top_k = 5;
  q.reinforce = false;
  return q;
}

/// Runs the queries round-robin, one per iteration, and sets the thread-CPU
/// latency counters. False (the benchmark skipped with the error) when one fails.
bool MeasureQueries(benchmark::State& state, memory::LtmStore& store, const std::vector<LtmQuery>& queries) {
  loadgen::Histogram us;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t = bench::ThreadCpuMicros();
    auto hits = store.Query(queries[i++ % queries.size()]);
    us.Record(bench::ThreadCpuMicros() - t);
    if (!hits.ok()) {
      state.SkipWithError(hits.status().ToString().c_str());
      return false;
    }
  }
  bench::SetLatencyCounters(state, us);
  return true;
}

/// The ids the exact store ranks first for each query (the recall reference
/// of the HNSW store), computed once per fixture size: the exact store must be
/// closed before the HNSW store can open the same file.
const std::vector<std::set<std::string>>& ExactAnswers(long n, const std::vector<LtmQuery>& queries) {
  static std::map<long, std::vector<std::set<std::string>>> cache;
  auto [it, fresh] = cache.try_emplace(n);
  if (!fresh) return it->second;
  StoreFixtureOpen& exact = OpenStore(n, memory::IndexKind::kExact);
  if (!exact.store) return it->second;
  for (const auto& q : queries) {
    std::set<std::string> ids;
    if (const auto truth = exact.store->Query(q); truth.ok()) {
      for (const auto& h : *truth) ids.insert(h.event.id);
    }
    it->second.push_back(std::move(ids));
  }
  return it->second;
}

void BM_StoreQuery(benchmark::State& state, memory::IndexKind kind, long n) {
  std::mt19937_64 rng(99);
  const Embeddings emb(n);
  std::vector<LtmQuery> queries;
  for (int i = 0; i < 64; ++i) queries.push_back(QueryFor(rng, emb));
  const bool hnsw = kind == memory::IndexKind::kHnsw;
  const std::vector<std::set<std::string>>* truth = hnsw ? &ExactAnswers(n, queries) : nullptr;
  StoreFixtureOpen& f = OpenStore(n, kind);
  if (!f.store) {
    state.SkipWithError("cannot build or open the LTM fixture");
    return;
  }
  if (!MeasureQueries(state, *f.store, queries)) return;
  state.counters["open_s"] = f.open_s;
  state.counters["events"] = static_cast<double>(n);
  if (hnsw) {
    state.counters["graph_built"] = f.graph_built;
    // Recall@5 of the final ranked hits against the exact store on the same file.
    if (truth->size() == queries.size()) {
      double found = 0, total = 0;
      for (std::size_t i = 0; i < queries.size(); ++i) {
        const auto approx = f.store->Query(queries[i]);
        if (!approx.ok()) continue;
        for (const auto& h : *approx) found += (*truth)[i].contains(h.event.id) ? 1 : 0;
        total += static_cast<double>((*truth)[i].size());
      }
      state.counters["recall_at_5"] = total > 0 ? found / total : 0.0;
    }
  }
}

/// Set-similarity re-ranking of one retrieval: the (coded) frame set of the
/// query against the 64 image candidates' 8-bit frame codes (LtmConfig::
/// frame_rerank_pool), 9 frames x 372 values each, as Store/Query does on
/// top of the index search when the query carries a frame set.
void BM_FrameRerank(benchmark::State& state) {
  constexpr int kFrames = 9, kLength = 372, kPool = 64;
  std::mt19937_64 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  auto unit_set = [&] {
    std::vector<float> set(kFrames * kLength);
    for (int f = 0; f < kFrames; ++f) {
      double sq = 0.0;
      for (int k = 0; k < kLength; ++k) {
        const float v = g(rng);
        set[static_cast<std::size_t>(f * kLength + k)] = v;
        sq += static_cast<double>(v) * v;
      }
      for (int k = 0; k < kLength; ++k)
        set[static_cast<std::size_t>(f * kLength + k)] /= static_cast<float>(std::sqrt(sq));
    }
    return set;
  };
  std::vector<memory::FrameCodes> pool;
  for (int i = 0; i < kPool; ++i) pool.emplace_back(unit_set());
  const memory::FrameCodes query(unit_set());
  loadgen::Histogram us;
  double sink = 0.0;
  for (auto _ : state) {
    const auto t = bench::ThreadCpuMicros();
    for (const auto& c : pool) sink += c.SimilarityTo(query);
    us.Record(bench::ThreadCpuMicros() - t);
  }
  benchmark::DoNotOptimize(sink);
  bench::SetLatencyCounters(state, us);
}
BENCHMARK(BM_FrameRerank)->Name("Store/FrameRerank/64")->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- place recall at scale

constexpr int kPlaceFrames = 9;
constexpr int kPlaceFrameLength = 372;  // agent::kPlaceFrameLength

/// Frame sets of "places": each cluster is a base set of nine unit frames; an
/// event seen there is the base plus per-frame noise (renormalised), so
/// frames of one place resemble each other as the real descriptors do
/// (same-place set similarity ~0.8, other places ~0.1).
class PlaceSets {
 public:
  PlaceSets(int clusters, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    for (int c = 0; c < clusters; ++c)
      bases_.push_back(Noisy(std::vector<float>(kSetLength, 0.0f), 1.0, rng));
  }
  std::vector<float> Draw(std::size_t cluster, std::mt19937_64& rng) const {
    return Noisy(bases_[cluster % bases_.size()], 0.5, rng);
  }
  std::size_t clusters() const { return bases_.size(); }

  /// The pooled vector the image index searches: the frames' mean, unit,
  /// zero-padded to the embedding dimension (as ImageDescriptorEmbedder).
  static std::vector<float> Pooled(const std::vector<float>& set) {
    std::vector<float> pooled(kDim, 0.0f);
    for (int f = 0; f < kPlaceFrames; ++f)
      for (int k = 0; k < kPlaceFrameLength; ++k)
        pooled[static_cast<std::size_t>(k)] += set[static_cast<std::size_t>(f * kPlaceFrameLength + k)];
    Normalise(pooled.data(), pooled.size());
    return pooled;
  }

 private:
  static constexpr std::size_t kSetLength = kPlaceFrames * kPlaceFrameLength;
  static void Normalise(float* v, std::size_t n) {
    double sq = 0.0;
    for (std::size_t i = 0; i < n; ++i) sq += static_cast<double>(v[i]) * v[i];
    const auto inv = static_cast<float>(1.0 / std::sqrt(std::max(sq, 1e-30)));
    for (std::size_t i = 0; i < n; ++i) v[i] *= inv;
  }
  static std::vector<float> Noisy(std::vector<float> set, double sigma_per_value, std::mt19937_64& rng) {
    // sigma scaled so that a unit frame gets noise of norm ~sigma_per_value.
    std::normal_distribution<float> g(0.0f,
                                      static_cast<float>(sigma_per_value / std::sqrt(kPlaceFrameLength)));
    for (float& v : set) v += g(rng);
    for (int f = 0; f < kPlaceFrames; ++f) Normalise(set.data() + f * kPlaceFrameLength, kPlaceFrameLength);
    return set;
  }
  std::vector<std::vector<float>> bases_;
};

// CacheDir()/ltm-places-<n>.db: n events with frame sets (3.3 KB of float32
// per event on disk), one place per 50 events.
Result<std::string> PlaceStoreFixture(long n) {
  const bench::ClusteredUnits text(kDim, static_cast<int>(ClustersFor(n)), 303);
  const PlaceSets places(static_cast<int>(std::max(10L, n / 50)), 404);
  return CachedStore("ltm-places", n, static_cast<std::uint64_t>(n) * 104729,
                     [&](std::mt19937_64& rng, long i) {
                       LtmEvent e = bench::RandomLtmEvent(rng, 1, kNs, static_cast<double>(i));
                       e.text_embedding = text.Draw(rng() % text.clusters(), rng);
                       e.frame_set = places.Draw(rng() % places.clusters(), rng);
                       e.image_embedding = PlaceSets::Pooled(e.frame_set);
                       return e;
                     });
}

/// Place recall as the pipeline issues it on every STM+LTM event: the frame
/// set and its pooled vector, discrepancy 1 (rank by the frames), 24 hits
/// (3 x place_top_k), no reinforcement. The image index proposes
/// LtmConfig::frame_rerank_pool (64) candidates that the set similarity re-ranks.
void BM_PlaceRecall(benchmark::State& state, memory::IndexKind kind, long n) {
  static std::map<std::pair<long, int>, std::unique_ptr<memory::LtmStore>> cache;
  auto& store = cache[{n, static_cast<int>(kind)}];
  double open_s = 0.0;
  if (!store) {
    // One process per database: the other kind's store of this file closes first.
    for (auto& [key, other] : cache) {
      if (key.first == n && key.second != static_cast<int>(kind)) other.reset();
    }
    auto path = PlaceStoreFixture(n);
    if (!path.ok()) {
      state.SkipWithError(path.status().ToString().c_str());
      return;
    }
    memory::LtmConfig cfg;
    cfg.index = kind;
    const auto t = Clock::now();
    auto opened = memory::LtmStore::Open(*path, cfg);
    open_s = std::chrono::duration<double>(Clock::now() - t).count();
    if (!opened.ok()) {
      state.SkipWithError(opened.status().ToString().c_str());
      return;
    }
    store = std::move(*opened);
  }
  std::mt19937_64 rng(77);
  const bench::ClusteredUnits text(kDim, static_cast<int>(ClustersFor(n)), 303);
  const PlaceSets places(static_cast<int>(std::max(10L, n / 50)), 404);
  std::vector<LtmQuery> queries;
  for (int i = 0; i < 64; ++i) {
    LtmQuery q;
    q.ns = kNs;
    q.text_embedding = text.Draw(rng() % text.clusters(), rng);
    q.frame_set = places.Draw(rng() % places.clusters(), rng);
    q.image_embedding = PlaceSets::Pooled(q.frame_set);
    q.discrepancy = 1.0;
    q.top_k = 24;
    q.reinforce = false;
    queries.push_back(std::move(q));
  }
  if (!MeasureQueries(state, *store, queries)) return;
  state.counters["events"] = static_cast<double>(n);
  if (open_s > 0.0) state.counters["open_s"] = open_s;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (const long n : Sizes()) {
    for (const auto kind : {memory::IndexKind::kExact, memory::IndexKind::kHnsw}) {
      const std::string name(memory::IndexKindName(kind));
      for (const bool clustered : {false, true}) {
        benchmark::RegisterBenchmark(
            ("Index/Search/" + name + "/" + (clustered ? "clustered" : "random") + "/" + std::to_string(n))
                .c_str(),
            BM_IndexSearch, kind, n, clustered)
            ->Unit(benchmark::kMicrosecond);
      }
      benchmark::RegisterBenchmark(("Store/Query/" + name + "/" + std::to_string(n)).c_str(), BM_StoreQuery,
                                   kind, n)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("Store/PlaceRecall/" + name + "/" + std::to_string(n)).c_str(),
                                   BM_PlaceRecall, kind, n)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
