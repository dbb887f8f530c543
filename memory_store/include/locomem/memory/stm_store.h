// StmStore: where a memory process keeps short-term memory (`stm.store`).
//
// Two implementations behind one interface:
//   - process (OpenProcessStm): ShortTermMemory, inside this process. Sessions
//     are private to the process, so one memory process serves a site.
//   - postgres (OpenPostgresStm, postgres_stm.h): UNLOGGED tables in the
//     PostgreSQL database that holds the LTM, so every memory replica reads
//     and appends the same sessions and a prediction replica that takes over
//     a session finds its STM.
// Both keep the semantics of ShortTermMemory (stm.h): capture-time window,
// per-session cap, appends never older than the session's newest entry
// (FAILED_PRECONDITION), idle eviction, and StmContext::session_events.
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locomem/memory/ltm_config.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/memory/stm.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::memory {

class StmStore {
 public:
  virtual ~StmStore() = default;

  /// Appends and prunes; returns the entries left in the session. See
  /// ShortTermMemory::Append for the errors. UNAVAILABLE when the store cannot
  /// be reached (nothing was appended).
  virtual Result<int> Append(const std::string& session_id, const StmEntry& entry) = 0;
  /// See ShortTermMemory::Context.
  virtual Result<StmContext> Context(const std::string& session_id, std::optional<double> as_of) = 0;
  /// Removes the session; returns whether it existed.
  virtual Result<bool> Clear(const std::string& session_id) = 0;
  /// All live sessions, sorted by id.
  virtual Result<std::vector<SessionSummary>> List() = 0;
  /// Evicts sessions idle past StmConfig::idle_eviction; returns how many.
  virtual Result<std::size_t> EvictIdle() = 0;
  /// Number of live sessions.
  virtual Result<std::size_t> SessionCount() = 0;
  /// "process" or "postgres:<redacted DSN>", for logs.
  virtual std::string Describe() const = 0;
};

/// The in-process STM. `clock` drives idle eviction (empty = steady_clock).
std::unique_ptr<StmStore> OpenProcessStm(const StmConfig& config, ShortTermMemory::SteadyClock clock = {});

/// The STM `config.store` names: in-process, or PostgreSQL over `postgres`
/// (its DSN is the LTM's, `ltm.postgres.dsn` / LOCOMEM_PG_DSN).
Result<std::unique_ptr<StmStore>> OpenStm(const StmConfig& config, const PostgresOptions& postgres,
                                          ShortTermMemory::SteadyClock clock = {});

}  // namespace locomem::memory
