// Scale-out figures of the PostgreSQL system of record (docs/DEPLOYMENT.md
// "Scaling out"), measured on the database LOCOMEM_PG_DSN names (a scratch
// database: the benchmark writes its own namespaces into it):
//   adds   durable adds through PostgreSQL: 8 threads x single adds (the group
//          commit batches them) and AddBatch of 100, events/s;
//   lag    replication lag: replica A adds at 100 events/s for 20 s; the time
//          from A's acknowledgement until replica B can query the event
//          (B's follower, LISTEN/NOTIFY + catch-up), p50/p99/max;
//   query  a replica opened on a namespace of 100k events (HNSW), its index
//          build time, then 2000 queries (reinforce off): p50/p99 wall time.
// Usage: LOCOMEM_PG_DSN='host=... dbname=...' locomem_bench_scaleout [adds|lag|query ...]
// Sizes: LOCOMEM_BENCH_SCALE_EVENTS (100000), LOCOMEM_BENCH_SCALE_ADDS (20000).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.h"
#include "locomem/loadgen/histogram.h"
#include "locomem/memory/ltm_store.h"

namespace {

using namespace locomem;
using Clock = std::chrono::steady_clock;

constexpr int kDim = 768;

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}
std::int64_t Micros(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
}

/// A percentile of a histogram of microseconds, in milliseconds.
double PercentileMs(const loadgen::Histogram& us, double percentile) {
  return static_cast<double>(us.ValueAtPercentile(percentile)) / 1000.0;
}

std::unique_ptr<memory::LtmStore> OpenStore(const std::string& dsn, memory::IndexKind index) {
  memory::LtmConfig config;
  config.store = memory::StoreKind::kPostgres;
  config.postgres.dsn = dsn;
  config.index = index;
  auto store = memory::LtmStore::Open("", config);
  if (!store.ok()) {
    std::fprintf(stderr, "cannot open the store: %s\n", store.status().ToString().c_str());
    std::exit(1);
  }
  return std::move(*store);
}

std::string RunTag() {
  return std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
}

void Adds(const std::string& dsn) {
  const long total = bench::EnvLong("LOCOMEM_BENCH_SCALE_ADDS", 20000);
  auto store = OpenStore(dsn, memory::IndexKind::kExact);
  const std::string ns = "adds-" + RunTag();
  // The events are drawn before the clock starts: the figures are the store's.
  std::mt19937_64 rng(1);
  std::vector<LtmEvent> singles;
  std::vector<std::vector<LtmEvent>> batches;
  for (long i = 0; i < total; ++i) {
    singles.push_back(bench::RandomLtmEvent(rng, kDim, ns, static_cast<double>(i)));
    if (i % 100 == 0) batches.emplace_back();
    batches.back().push_back(bench::RandomLtmEvent(rng, kDim, ns + "-batch", static_cast<double>(i)));
  }
  {
    std::atomic<long> next{0};
    std::atomic<long> failed{0};
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t) {
      threads.emplace_back([&] {
        for (long i = next++; i < total; i = next++) {
          if (!store->Add(singles[static_cast<std::size_t>(i)]).ok()) ++failed;
        }
      });
    }
    for (auto& t : threads) t.join();
    const double s = Ms(Clock::now() - start) / 1000.0;
    std::printf("adds: 8 threads x Add: %ld events in %.2f s = %.0f events/s (%ld failed)\n", total, s,
                static_cast<double>(total) / s, failed.load());
  }
  {
    const auto start = Clock::now();
    long done = 0;
    for (const auto& batch : batches) {
      if (!store->AddBatch(batch).ok()) {
        std::fprintf(stderr, "AddBatch failed\n");
        std::exit(1);
      }
      done += static_cast<long>(batch.size());
    }
    const double s = Ms(Clock::now() - start) / 1000.0;
    std::printf("adds: AddBatch of 100: %ld events in %.2f s = %.0f events/s\n", done, s,
                static_cast<double>(done) / s);
  }
}

void Lag(const std::string& dsn) {
  auto a = OpenStore(dsn, memory::IndexKind::kExact);
  auto b = OpenStore(dsn, memory::IndexKind::kExact);
  const std::string ns = "lag-" + RunTag();
  constexpr int kEvents = 2000;  // 20 s at 100 events/s
  std::vector<Clock::time_point> acked(kEvents);
  std::atomic<int> acked_count{0};
  loadgen::Histogram lags;  // microseconds
  std::thread watcher([&] {
    int seen = 0;
    while (seen < kEvents) {
      auto stats = b->Stats(ns);
      const int visible = stats.ok() && !stats->empty() ? static_cast<int>(stats->at(0).events) : 0;
      const int ready = std::min(visible, acked_count.load());
      const auto now = Clock::now();
      for (; seen < ready; ++seen) lags.Record(Micros(now - acked[static_cast<std::size_t>(seen)]));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  std::mt19937_64 rng(7);
  const auto start = Clock::now();
  for (int i = 0; i < kEvents; ++i) {
    std::this_thread::sleep_until(start + std::chrono::milliseconds(10 * i));
    if (!a->Add(bench::RandomLtmEvent(rng, kDim, ns, static_cast<double>(i))).ok()) {
      std::fprintf(stderr, "add failed\n");
      std::exit(1);
    }
    acked[static_cast<std::size_t>(i)] = Clock::now();
    acked_count = i + 1;
  }
  watcher.join();
  std::printf("lag: %d events at 100/s, ack on A -> queryable on B: p50 %.1f ms, p99 %.1f ms, max %.1f ms\n",
              kEvents, PercentileMs(lags, 50), PercentileMs(lags, 99), PercentileMs(lags, 100));
}

void Query(const std::string& dsn) {
  const long events = bench::EnvLong("LOCOMEM_BENCH_SCALE_EVENTS", 100000);
  const std::string ns = "query-" + std::to_string(events);
  bench::ClusteredUnits units(kDim, static_cast<int>(std::max(1L, events / 500)), 11);
  {
    auto loader = OpenStore(dsn, memory::IndexKind::kExact);
    auto stats = loader->Stats(ns);
    long have = stats.ok() && !stats->empty() ? static_cast<long>(stats->at(0).events) : 0;
    std::mt19937_64 rng(static_cast<std::uint64_t>(have) + 5);
    const auto start = Clock::now();
    while (have < events) {
      std::vector<LtmEvent> batch;
      for (long i = 0; i < 1000 && have + i < events; ++i) {
        LtmEvent e = bench::RandomLtmEvent(rng, kDim, ns, static_cast<double>(have + i));
        e.text_embedding = units.Draw(static_cast<std::size_t>(have + i), rng);
        e.image_embedding = units.Draw(static_cast<std::size_t>(have + i), rng);
        batch.push_back(std::move(e));
      }
      if (!loader->AddBatch(batch).ok()) {
        std::fprintf(stderr, "loading failed\n");
        std::exit(1);
      }
      have += static_cast<long>(batch.size());
      if (have % 20000 == 0) std::fprintf(stderr, "loaded %ld of %ld\n", have, events);
    }
    std::fprintf(stderr, "fixture ready (%.1f s)\n", Ms(Clock::now() - start) / 1000.0);
  }
  const auto open_start = Clock::now();
  auto replica = OpenStore(dsn, memory::IndexKind::kHnsw);
  const double open_s = Ms(Clock::now() - open_start) / 1000.0;
  std::mt19937_64 rng(3);
  loadgen::Histogram wall;  // microseconds
  for (int i = 0; i < 2000; ++i) {
    LtmQuery q;
    q.ns = ns;
    q.text_embedding = units.Draw(static_cast<std::size_t>(i) * 7, rng);
    q.image_embedding = units.Draw(static_cast<std::size_t>(i) * 7, rng);
    q.reinforce = false;
    const auto t0 = Clock::now();
    if (!replica->Query(q).ok()) {
      std::fprintf(stderr, "query failed\n");
      std::exit(1);
    }
    wall.Record(Micros(Clock::now() - t0));
  }
  std::printf(
      "query: replica opened on %ld events (HNSW built) in %.1f s; 2000 queries: p50 %.2f ms, p99 %.2f ms\n",
      events, open_s, PercentileMs(wall, 50), PercentileMs(wall, 99));
}

}  // namespace

int main(int argc, char** argv) {
  const char* dsn = std::getenv("LOCOMEM_PG_DSN");
  if (dsn == nullptr || *dsn == '\0') {
    std::fprintf(stderr, "set LOCOMEM_PG_DSN to a scratch PostgreSQL database (see docs/DEPLOYMENT.md)\n");
    return 2;
  }
  std::vector<std::string> parts(argv + 1, argv + argc);
  if (parts.empty()) parts = {"adds", "lag", "query"};
  for (const auto& part : parts) {
    if (part == "adds") {
      Adds(dsn);
    } else if (part == "lag") {
      Lag(dsn);
    } else if (part == "query") {
      Query(dsn);
    } else {
      std::fprintf(stderr, "unknown part '%s' (adds, lag, query)\n", part.c_str());
      return 2;
    }
  }
  return 0;
}
