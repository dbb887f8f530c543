// Decision records at scale in PostgreSQL (docs/DECISIONS.md, "Cost"), on
// the database LOCOMEM_PG_DSN names (a scratch database: the benchmark
// replaces the records of namespace "bench" in it):
//   - list by session and a 60 s capture window (30 rows), through the
//     DecisionLog `locomem decisions --postgres list` and the services use;
//   - a gateway's own records without a session (its principal's index), a
//     page of 100 resumed at a random point;
//   - verify of the whole chain.
// The fixture (LOCOMEM_BENCH_DECISIONS records, default 1,000,000, of 1,000
// sessions and 10 gateways, correctly chained) is inserted once straight
// into ltm_decisions in multi-row INSERTs (the store's write path is the
// same per record) and kept while the count matches.
// Usage: LOCOMEM_PG_DSN='host=... dbname=...' locomem_bench_decisions_pg [lists N]
#include <libpq-fe.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "locomem/loadgen/histogram.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"

namespace {

using namespace locomem;

constexpr int kSessions = 1000;
constexpr int kGateways = 10;
constexpr double kStart = 1.76e9;
constexpr int kRowsPerInsert = 400;
constexpr const char* kNs = "bench";

bool Ok(PGresult* res, const char* what) {
  const auto st = PQresultStatus(res);
  const bool ok = st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK;
  if (!ok) std::fprintf(stderr, "%s: %s\n", what, PQresultErrorMessage(res));
  PQclear(res);
  return ok;
}

long Count(PGconn* conn) {
  PGresult* res = PQexec(conn, "SELECT count(*) FROM ltm_decisions WHERE namespace = 'bench'");
  const long n = PQresultStatus(res) == PGRES_TUPLES_OK ? std::atol(PQgetvalue(res, 0, 0)) : -1;
  PQclear(res);
  return n;
}

// Inserts `n` chained records of namespace "bench" (replacing any).
bool BuildFixture(PGconn* conn, long n) {
  if (!Ok(PQexec(conn, "BEGIN"), "BEGIN") ||
      !Ok(PQexec(conn, "DELETE FROM ltm_decisions WHERE namespace = 'bench'"), "DELETE"))
    return false;
  memory::DecisionRecord r = bench::SyntheticDecisionRecord(kNs);
  std::string prev(memory::kGenesisSha256);
  std::mt19937_64 rng(7);
  std::vector<std::string> values;
  std::vector<int> lengths, formats;
  const auto t0 = std::chrono::steady_clock::now();
  for (long start = 0; start < n; start += kRowsPerInsert) {
    const long rows = std::min<long>(kRowsPerInsert, n - start);
    std::string sql =
        "INSERT INTO ltm_decisions(namespace, seq, event_id, session_id, principal, capture_time, "
        "final_mode, "
        "needs_confirmation, body, prev_sha256, record_sha256) VALUES ";
    values.clear();
    formats.clear();
    for (long i = start; i < start + rows; ++i) {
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
      char capture[32];
      std::snprintf(capture, sizeof(capture), "%.17g", r.capture_time);
      const std::size_t base = values.size();
      if (i > start) sql += ',';
      sql += "(";
      for (int k = 1; k <= 11; ++k) sql += (k > 1 ? ",$" : "$") + std::to_string(base + k);
      sql += ")";
      for (const std::string& v : {r.ns, std::to_string(r.seq), r.event_id, r.session_id, r.principal,
                                   std::string(capture), std::to_string(static_cast<int>(r.final_mode)),
                                   std::string(r.needs_confirmation ? "true" : "false"), body, prev, hash}) {
        values.push_back(v);
        formats.push_back(values.size() - base == 9 ? 1 : 0);  // the body is bytea, sent as bytes
      }
      prev = hash;
    }
    std::vector<const char*> ptrs;
    lengths.clear();
    for (const auto& v : values) {
      ptrs.push_back(v.c_str());
      lengths.push_back(static_cast<int>(v.size()));
    }
    if (!Ok(PQexecParams(conn, sql.c_str(), static_cast<int>(ptrs.size()), nullptr, ptrs.data(),
                         lengths.data(), formats.data(), 0),
            "INSERT"))
      return false;
  }
  if (!Ok(PQexec(conn, "COMMIT"), "COMMIT") || !Ok(PQexec(conn, "ANALYZE ltm_decisions"), "ANALYZE"))
    return false;
  std::printf("fixture: %ld records inserted in %.1f s\n", n,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return true;
}

void Report(const char* what, const loadgen::Histogram& us, double rows) {
  auto ms = [&](double p) { return static_cast<double>(us.ValueAtPercentile(p)) / 1000.0; };
  std::printf("%-34s %6lld lists, %5.1f rows each: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", what,
              static_cast<long long>(us.count()), rows, ms(50), ms(99), ms(100));
}

}  // namespace

int main(int argc, char** argv) {
  const char* dsn = std::getenv("LOCOMEM_PG_DSN");
  if (dsn == nullptr || *dsn == '\0') {
    std::fprintf(stderr, "set LOCOMEM_PG_DSN to a scratch PostgreSQL database\n");
    return 2;
  }
  const long n = bench::EnvLong("LOCOMEM_BENCH_DECISIONS", 1000000);
  const int lists = argc > 2 && std::string(argv[1]) == "lists" ? std::atoi(argv[2]) : 2000;
  {
    memory::LtmConfig config;  // the schema, as the services create it
    config.store = memory::StoreKind::kPostgres;
    config.postgres.dsn = dsn;
    auto store = memory::LtmStore::Open("", config);
    if (!store.ok()) {
      std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
      return 1;
    }
  }
  PGconn* conn = PQconnectdb(dsn);
  if (PQstatus(conn) != CONNECTION_OK) {
    std::fprintf(stderr, "%s", PQerrorMessage(conn));
    return 1;
  }
  const bool ready = Count(conn) == n || BuildFixture(conn, n);
  PQfinish(conn);
  if (!ready) return 1;

  memory::PostgresOptions options;
  options.dsn = dsn;
  auto log = memory::OpenPostgresDecisionLog(options);
  if (!log.ok()) {
    std::fprintf(stderr, "%s\n", log.status().ToString().c_str());
    return 1;
  }
  const double span = 2.0 * static_cast<double>(n / kSessions);
  std::mt19937_64 rng(11);
  for (int pass = 0; pass < 2; ++pass) {
    const bool own = pass == 1;
    loadgen::Histogram us;
    std::size_t rows = 0;
    for (int i = 0; i < lists; ++i) {
      memory::DecisionQuery q;
      q.ns = kNs;
      if (own) {
        q.principal = "gateway-" + std::to_string(rng() % kGateways);
        q.after_seq = static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(n));
        q.limit = 100;
      } else {
        q.session_id = "worker-" + std::to_string(rng() % kSessions);
        q.from = kStart + std::uniform_real_distribution<double>(0.0, std::max(0.0, span - 60.0))(rng);
        q.to = *q.from + 60.0;
        q.limit = 100;
      }
      const auto t0 = std::chrono::steady_clock::now();
      auto page = (*log)->List(q);
      us.Record(std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
                    .count());
      if (!page.ok()) {
        std::fprintf(stderr, "%s\n", page.status().ToString().c_str());
        return 1;
      }
      rows += page->records.size();
    }
    Report(own ? "list --principal (a gateway's own)" : "list --session --from --to (60 s)", us,
           static_cast<double>(rows) / lists);
  }
  const auto v0 = std::chrono::steady_clock::now();
  auto report = (*log)->Verify(kNs);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - v0).count();
  if (!report.ok() || report->first_break || report->records != n) {
    std::fprintf(stderr, "verify did not find the intact chain\n");
    return 1;
  }
  std::printf("verify: %lld records in %.1f s (%.0f records/s)\n", static_cast<long long>(report->records),
              seconds, static_cast<double>(report->records) / seconds);
  return 0;
}
