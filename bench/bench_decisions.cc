// Decision records at scale (docs/DECISIONS.md): `list` by session and
// capture-time window over a file of LOCOMEM_BENCH_DECISIONS records
// (default 1,000,000), through the same DecisionLog `locomem decisions list`
// uses, and `verify` of the whole chain.
//
// The fixture is built once per size and cached (CacheDir()): a valid LTM
// file whose decisions table holds records of kSessions sessions, one event
// every 2 s per session, each with the seven evidence distributions of an
// STM+LTM answer, correctly chained. It is written in one transaction
// straight into the table (the store's own write path costs the same per
// record and is measured by bench_pipeline's record=1 rows).
#include <sqlite3.h>

#include <random>

#include "bench_support.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"

namespace {

using namespace locomem;

constexpr int kSessions = 1000;
constexpr int kGateways = 10;  // each answered a tenth of the records
constexpr double kStart = 1.76e9;

/// The cached file of `n` records (built when missing).
std::string Fixture(long n) {
  const auto path = bench::CacheDir() / ("decisions-v7-" + std::to_string(n) + ".db");
  if (std::filesystem::exists(path)) return path.string();
  const auto partial = path.string() + ".partial";
  std::filesystem::remove(partial);
  {
    auto store = memory::LtmStore::Open(partial);  // the schema, as the service creates it
    if (!store.ok() || !(*store)->Close().ok()) return "";
  }
  sqlite3* db = nullptr;
  if (sqlite3_open(partial.c_str(), &db) != SQLITE_OK) return "";
  sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
  sqlite3_stmt* ins = nullptr;
  sqlite3_prepare_v2(db,
                     "INSERT INTO decisions(namespace, seq, event_id, session_id, capture_time, final_mode, "
                     "needs_confirmation, body, prev_sha256, record_sha256, principal) "
                     "VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                     -1, &ins, nullptr);
  memory::DecisionRecord r = bench::SyntheticDecisionRecord("default");
  std::string prev(memory::kGenesisSha256);
  std::mt19937_64 rng(7);
  for (long i = 0; i < n; ++i) {
    r.seq = i + 1;
    r.event_id = "evt-" + std::to_string(i);
    r.session_id = "worker-" + std::to_string(i % kSessions);
    r.principal = "gateway-" + std::to_string(i % kGateways);
    r.capture_time = kStart + 2.0 * static_cast<double>(i / kSessions);
    r.received_at = r.capture_time + 0.05;
    r.answered_at = r.received_at + 0.004;
    r.final_mode = ModeAt(static_cast<int>(rng() % kModeCount));
    r.original_mode = r.final_mode;
    r.needs_confirmation = rng() % 20 == 0;
    r.final_probability = 0.5 + 0.5 * static_cast<double>(rng() % 1000) / 1000.0;
    const std::string body = memory::CanonicalDecisionBody(r);
    const std::string hash = memory::ChainSha256(prev, body);
    sqlite3_bind_text(ins, 1, r.ns.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(ins, 2, r.seq);
    sqlite3_bind_text(ins, 3, r.event_id.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 4, r.session_id.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(ins, 5, r.capture_time);
    sqlite3_bind_int64(ins, 6, static_cast<std::int64_t>(r.final_mode));
    sqlite3_bind_int64(ins, 7, r.needs_confirmation ? 1 : 0);
    sqlite3_bind_text(ins, 8, body.c_str(), static_cast<int>(body.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 9, prev.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 10, hash.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 11, r.principal.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(ins) != SQLITE_DONE) {
      sqlite3_finalize(ins);
      sqlite3_close(db);
      return "";
    }
    sqlite3_reset(ins);
    prev = hash;
  }
  sqlite3_finalize(ins);
  const bool ok = sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  if (!ok) return "";
  std::filesystem::rename(partial, path);
  return path.string();
}

/// The decision log of the `n`-record fixture (built on first use).
Result<std::unique_ptr<memory::DecisionLog>> OpenFixture(long n) {
  const std::string path = Fixture(n);
  if (path.empty()) return Internal("the decision fixture could not be built");
  return memory::OpenSqliteDecisionLog(path);
}

/// `list --session S --from T --to T+60`: one worker's minute (30 records), random session and time.
void BM_ListSessionWindow(benchmark::State& state) {
  const long n = bench::EnvLong("LOCOMEM_BENCH_DECISIONS", 1000000);
  auto log = OpenFixture(n);
  if (!log.ok()) {
    state.SkipWithError(log.status().ToString().c_str());
    return;
  }
  const double span = 2.0 * static_cast<double>(n / kSessions);
  std::mt19937_64 rng(11);
  loadgen::Histogram wall_us;
  loadgen::Histogram cpu_us;
  std::size_t rows = 0;
  for (auto _ : state) {
    memory::DecisionQuery q;
    q.ns = "default";
    q.session_id = "worker-" + std::to_string(rng() % kSessions);
    q.from = kStart + std::uniform_real_distribution<double>(0.0, std::max(0.0, span - 60.0))(rng);
    q.to = *q.from + 60.0;
    q.limit = 100;
    const auto t0 = std::chrono::steady_clock::now();
    const auto c0 = bench::ThreadCpuMicros();
    auto page = (*log)->List(q);
    cpu_us.Record(bench::ThreadCpuMicros() - c0);
    wall_us.Record(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
    if (!page.ok()) {
      state.SkipWithError(page.status().ToString().c_str());
      break;
    }
    rows += page->records.size();
  }
  bench::SetLatencyCounters(state, wall_us);
  bench::SetLatencyCounters(state, cpu_us, "cpu_");
  state.counters["records"] = static_cast<double>(n);
  state.counters["rows_per_list"] =
      static_cast<double>(rows) / static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
}
BENCHMARK(BM_ListSessionWindow)
    ->Name("Decisions/ListSessionWindow")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

/// A gateway's own list without a session (its principal's index), a page
/// of 100 resumed at a random point of the chain.
void BM_ListOwnRecords(benchmark::State& state) {
  const long n = bench::EnvLong("LOCOMEM_BENCH_DECISIONS", 1000000);
  auto log = OpenFixture(n);
  if (!log.ok()) {
    state.SkipWithError(log.status().ToString().c_str());
    return;
  }
  std::mt19937_64 rng(13);
  loadgen::Histogram wall_us;
  for (auto _ : state) {
    memory::DecisionQuery q;
    q.ns = "default";
    q.principal = "gateway-" + std::to_string(rng() % kGateways);
    q.after_seq = static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(n));
    q.limit = 100;
    const auto t0 = std::chrono::steady_clock::now();
    auto page = (*log)->List(q);
    wall_us.Record(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
    if (!page.ok()) {
      state.SkipWithError(page.status().ToString().c_str());
      break;
    }
  }
  bench::SetLatencyCounters(state, wall_us);
  state.counters["records"] = static_cast<double>(n);
}
BENCHMARK(BM_ListOwnRecords)->Name("Decisions/ListOwnRecords")->Unit(benchmark::kMillisecond)->MinTime(3.0);

/// `verify` of the whole file: every record parsed and hashed.
void BM_VerifyChain(benchmark::State& state) {
  const long n = bench::EnvLong("LOCOMEM_BENCH_DECISIONS", 1000000);
  auto log = OpenFixture(n);
  if (!log.ok()) {
    state.SkipWithError(log.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto report = (*log)->Verify("");
    if (!report.ok() || report->first_break || report->records != n) {
      state.SkipWithError("verify did not find the intact chain");
      break;
    }
  }
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VerifyChain)->Name("Decisions/Verify")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
