// EmbeddedMemory: the in-process MemoryBackend (STM + durable LTM in one
// process, no network). The agent uses it when it runs embedded; the memory
// service wraps it behind gRPC.
//
// Ownership: owns its StmStore (in process, or PostgreSQL with `stm.store:
// postgres`) and LtmStore. Thread safety: every
// method may be called concurrently (see ShortTermMemory and LtmStore).
// Deadlines in CallOptions are checked before work starts: a call whose
// deadline already passed returns DEADLINE_EXCEEDED and changes nothing.
#pragma once

#include <memory>
#include <string>

#include "locomem/memory/ltm_config.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/memory/stm.h"
#include "locomem/memory/stm_store.h"

namespace locomem::memory {

struct EmbeddedMemoryConfig {
  /// SQLite file of the LTM (created when missing); ":memory:" for a throwaway store.
  std::string db_path = ":memory:";
  StmConfig stm;
  LtmConfig ltm;
  /// Injected steady clock for STM idle eviction (tests); empty = steady_clock::now.
  ShortTermMemory::SteadyClock clock;
};

class EmbeddedMemory final : public MemoryBackend {
 public:
  /// Validates the config and opens the LTM store (see LtmStore::Open).
  static Result<std::unique_ptr<EmbeddedMemory>> Open(EmbeddedMemoryConfig config);
  /// A fresh throwaway memory with the default config (":memory:"), as a
  /// MemoryBackend: the scratch memory of a fit or a test.
  static Result<std::unique_ptr<MemoryBackend>> OpenScratch();

  Status AppendStm(const std::string& session_id, const StmEntry& entry,
                   const CallOptions& opts = {}) override;
  Result<StmContext> GetStmContext(const std::string& session_id, std::optional<double> as_of,
                                   const CallOptions& opts = {}) override;
  Result<bool> ClearSession(const std::string& session_id, const CallOptions& opts = {}) override;
  Result<std::vector<SessionSummary>> ListSessions(const CallOptions& opts = {}) override;

  Result<std::string> AddLtmEvent(const LtmEvent& event, const CallOptions& opts = {}) override;
  Result<std::vector<std::string>> AddLtmEvents(const std::vector<LtmEvent>& events,
                                                const CallOptions& opts = {}) override;
  Result<std::vector<LtmHit>> QueryLtm(const LtmQuery& query, const CallOptions& opts = {}) override;
  Result<MaintenanceReport> RunMaintenance(std::optional<double> as_of, const std::string& ns,
                                           const CallOptions& opts = {}) override;
  Result<std::vector<NamespaceStats>> GetLtmStats(const std::string& ns,
                                                  const CallOptions& opts = {}) override;
  Status DeleteLtmEvent(const std::string& id, const CallOptions& opts = {}) override;
  Result<LtmEvent> LabelLtmEvent(const std::string& id, Mode confirmed_mode,
                                 const CallOptions& opts = {}) override;
  Result<LtmEvent> GetLtmEvent(const std::string& id, const CallOptions& opts = {}) override;
  Result<StoredModel> PutModel(const StoredModel& model, const CallOptions& opts = {}) override;
  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind, const CallOptions& opts = {}) override;
  bool Reachable() override { return true; }

  /// Direct access for the service (metrics, eviction sweeps) and tests.
  StmStore& stm() { return *stm_; }
  LtmStore& ltm() { return *ltm_; }
  /// Closes the LTM database; later LTM calls fail with UNAVAILABLE.
  Status Close() { return ltm_->Close(); }

 private:
  EmbeddedMemory(std::unique_ptr<StmStore> stm, std::unique_ptr<LtmStore> ltm)
      : stm_(std::move(stm)), ltm_(std::move(ltm)) {}

  std::unique_ptr<StmStore> stm_;
  std::unique_ptr<LtmStore> ltm_;
};

}  // namespace locomem::memory
