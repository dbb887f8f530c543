// The memory interface the agent talks to.
//
// Two implementations: EmbeddedMemory (memory_store/, in-process STM + LTM
// over SQLite) and RemoteMemory (services/common/, a gRPC client of
// locomem-memory). The agent never knows which one it has, so it runs
// embedded or distributed unchanged.
//
// Thread safety: every method may be called concurrently from many threads.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "locomem/status.h"
#include "locomem/stored_model.h"
#include "locomem/types.h"

namespace locomem::memory {

using Deadline = std::chrono::steady_clock::time_point;

/// Per-call options. `deadline` is propagated to the remote service.
struct CallOptions {
  std::optional<Deadline> deadline;
};

struct SessionSummary {
  std::string session_id;
  int entries = 0;
  double newest_timestamp = 0.0;
};

struct NamespaceStats {
  std::string ns;
  std::int64_t events = 0;
  std::int64_t safety_critical = 0;
  std::int64_t labelled = 0;
  int dimension = 0;
  double mean_importance = 0.0;
};

struct MaintenanceReport {
  std::int64_t decayed = 0;
  std::int64_t pruned = 0;
};

class MemoryBackend {
 public:
  virtual ~MemoryBackend() = default;

  // --- STM ---
  /// Appends to the session (creating it). Rejects timestamps older than the
  /// session's newest entry with FAILED_PRECONDITION. Prunes the window.
  virtual Status AppendStm(const std::string& session_id, const StmEntry& entry,
                           const CallOptions& opts = {}) = 0;
  /// Context as of `as_of` (capture time; nullopt = newest entry's time).
  /// An unknown session yields an empty context, not an error.
  virtual Result<StmContext> GetStmContext(const std::string& session_id, std::optional<double> as_of,
                                           const CallOptions& opts = {}) = 0;
  /// Returns whether the session existed.
  virtual Result<bool> ClearSession(const std::string& session_id, const CallOptions& opts = {}) = 0;
  virtual Result<std::vector<SessionSummary>> ListSessions(const CallOptions& opts = {}) = 0;

  // --- LTM ---
  /// Durable when OK is returned. Returns the event id.
  virtual Result<std::string> AddLtmEvent(const LtmEvent& event, const CallOptions& opts = {}) = 0;
  /// One transaction; all or nothing.
  virtual Result<std::vector<std::string>> AddLtmEvents(const std::vector<LtmEvent>& events,
                                                        const CallOptions& opts = {}) = 0;
  virtual Result<std::vector<LtmHit>> QueryLtm(const LtmQuery& query, const CallOptions& opts = {}) = 0;
  /// Decay + prune as of a capture time (nullopt = newest event time, at most
  /// the wall clock); empty ns = all.
  virtual Result<MaintenanceReport> RunMaintenance(std::optional<double> as_of, const std::string& ns,
                                                   const CallOptions& opts = {}) = 0;
  virtual Result<std::vector<NamespaceStats>> GetLtmStats(const std::string& ns,
                                                          const CallOptions& opts = {}) = 0;
  virtual Status DeleteLtmEvent(const std::string& id, const CallOptions& opts = {}) = 0;
  virtual Result<LtmEvent> LabelLtmEvent(const std::string& id, Mode confirmed_mode,
                                         const CallOptions& opts = {}) = 0;
  virtual Result<LtmEvent> GetLtmEvent(const std::string& id, const CallOptions& opts = {}) = 0;

  // --- Fitted models (per LTM namespace and kind, locomem/stored_model.h) ---
  /// Stores a new version of the namespace's model of that kind, durable when
  /// OK; returns it with version, id and created_at set (the input's are
  /// ignored). INVALID_ARGUMENT for an empty namespace, an unknown kind, an
  /// empty body or one over 1 MiB, a description over 4 KiB.
  virtual Result<StoredModel> PutModel(const StoredModel& model, const CallOptions& opts = {}) = 0;
  /// The newest version of the namespace's model of that kind; NOT_FOUND (a
  /// normal answer: no model fitted yet) when there is none. INVALID_ARGUMENT
  /// for an empty namespace or an unknown kind.
  virtual Result<StoredModel> GetModel(const std::string& ns, ModelKind kind,
                                       const CallOptions& opts = {}) = 0;

  /// Cheap reachability check (health). Embedded memory is always reachable once open.
  virtual bool Reachable() = 0;
};

}  // namespace locomem::memory
