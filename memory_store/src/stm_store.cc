#include "locomem/memory/stm_store.h"

#include "locomem/memory/postgres_stm.h"

namespace locomem::memory {
namespace {

/// ShortTermMemory behind the StmStore interface; it cannot fail to reach
/// itself, so every result is OK unless ShortTermMemory refuses the input.
class ProcessStm final : public StmStore {
 public:
  ProcessStm(const StmConfig& config, ShortTermMemory::SteadyClock clock) : stm_(config, std::move(clock)) {}

  Result<int> Append(const std::string& session_id, const StmEntry& entry) override {
    return stm_.Append(session_id, entry);
  }
  Result<StmContext> Context(const std::string& session_id, std::optional<double> as_of) override {
    return stm_.Context(session_id, as_of);
  }
  Result<bool> Clear(const std::string& session_id) override { return stm_.Clear(session_id); }
  Result<std::vector<SessionSummary>> List() override { return stm_.List(); }
  Result<std::size_t> EvictIdle() override { return stm_.EvictIdle(); }
  Result<std::size_t> SessionCount() override { return stm_.SessionCount(); }
  std::string Describe() const override { return "process"; }

 private:
  ShortTermMemory stm_;
};

}  // namespace

std::unique_ptr<StmStore> OpenProcessStm(const StmConfig& config, ShortTermMemory::SteadyClock clock) {
  return std::make_unique<ProcessStm>(config, std::move(clock));
}

Result<std::unique_ptr<StmStore>> OpenStm(const StmConfig& config, const PostgresOptions& postgres,
                                          ShortTermMemory::SteadyClock clock) {
  LOCOMEM_RETURN_IF_ERROR(ValidateStmConfig(config));
  if (config.store == StmStoreKind::kPostgres) return OpenPostgresStm(config, postgres);
  return OpenProcessStm(config, std::move(clock));
}

}  // namespace locomem::memory
