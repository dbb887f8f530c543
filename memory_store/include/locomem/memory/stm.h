// Short-term memory (STM): one time-ordered list of recent events per worker
// session (docs/METHOD.md, STM).
//
// Times are the events' capture times (seconds), never the server's clock, so
// a replayed recording behaves like the live session. The retention window
// (default 45 s) is applied relative to capture times on every append and
// every read. Only idle-session eviction uses a clock: a steady clock that is
// injected so tests can drive it.
//
// Thread safety: all methods may be called concurrently. Sessions are spread
// over independently locked shards (hash of the session id), so sessions in
// different shards never contend; there is no global lock.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::memory {

/// Where STM lives (`stm.store`).
enum class StmStoreKind {
  kProcess,   ///< in the memory process (ShortTermMemory, the default)
  kPostgres,  ///< PostgreSQL UNLOGGED tables shared by every replica (postgres_stm.h)
};

/// "process" / "postgres".
const char* StmStoreKindName(StmStoreKind kind);

struct StmConfig {
  StmStoreKind store = StmStoreKind::kProcess;
  /// Connections to PostgreSQL a kPostgres STM keeps open (>= 1); concurrent
  /// calls beyond this wait for a free one.
  std::size_t postgres_connections = 4;
  /// Entries older than this (relative to the time of the read or append) are dropped.
  double retention_seconds = 45.0;
  /// Oldest entries are dropped beyond this many per session (>= 1).
  std::size_t max_entries_per_session = 256;
  /// Sessions untouched (no append, read) for this long are evicted; zero disables eviction.
  std::chrono::steady_clock::duration idle_eviction = std::chrono::minutes(30);
  /// Number of independently locked shards (>= 1).
  std::size_t shards = 16;
};

/// Validates ranges (retention > 0, cap >= 1, shards >= 1, eviction >= 0).
Status ValidateStmConfig(const StmConfig& config);

/// Renders a capture time for a context line. Offsets into a recording
/// (t < 1e9 s) print as seconds with 3 decimals ("12.345s"); Unix times print as
/// UTC wall-clock time with milliseconds ("14:03:07.250Z").
std::string FormatStmTimestamp(double timestamp);

/// "At {timestamp}: {mode} in a {environment} environment, interacting with a {primary_object}".
std::string FormatStmLine(const StmEntry& entry);

class ShortTermMemory {
 public:
  using SteadyClock = std::function<std::chrono::steady_clock::time_point()>;

  /// `config` must satisfy ValidateStmConfig (invalid values are clamped to the
  /// nearest valid one). `clock` defaults to std::chrono::steady_clock::now.
  explicit ShortTermMemory(StmConfig config = {}, SteadyClock clock = {});
  ShortTermMemory(const ShortTermMemory&) = delete;
  ShortTermMemory& operator=(const ShortTermMemory&) = delete;

  /// Appends `entry` to the session (created on first use) and prunes entries
  /// outside the window ending at entry.timestamp. Returns the number of
  /// entries left. INVALID_ARGUMENT for an empty session id or a non-finite
  /// timestamp; FAILED_PRECONDITION when entry.timestamp is older than the
  /// session's newest entry (equal timestamps are accepted, in arrival order).
  Result<int> Append(const std::string& session_id, const StmEntry& entry);

  /// Entries with as_of - retention <= timestamp <= as_of, newest first, and
  /// their context lines. `as_of` = nullopt means the newest entry's time. A
  /// read at or after the session's newest entry also prunes what fell out of
  /// the window for good; a read of an earlier moment only filters. An unknown
  /// session yields an empty context.
  StmContext Context(const std::string& session_id, std::optional<double> as_of);

  /// Removes the session; returns whether it existed.
  bool Clear(const std::string& session_id);

  /// All live sessions (after evicting idle ones), sorted by id.
  std::vector<SessionSummary> List();

  /// Evicts sessions idle for longer than config.idle_eviction; returns how many.
  std::size_t EvictIdle();

  /// Number of live sessions (idle ones may still be counted until evicted).
  std::size_t SessionCount() const;

  const StmConfig& config() const { return config_; }

 private:
  struct Session {
    std::deque<StmEntry> entries;  // oldest first
    std::int64_t appended = 0;     // entries ever appended (StmContext::session_events)
    std::chrono::steady_clock::time_point last_touched;
  };
  struct Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, Session> sessions;
  };

  Shard& ShardFor(const std::string& session_id);
  void PruneOlderThan(Session& session, double cutoff) const;
  std::size_t EvictIdleLocked(Shard& shard, std::chrono::steady_clock::time_point now) const;

  StmConfig config_;
  SteadyClock clock_;
  std::vector<std::unique_ptr<Shard>> shards_;
};

}  // namespace locomem::memory
