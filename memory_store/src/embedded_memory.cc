#include "locomem/memory/embedded_memory.h"

#include <cmath>

namespace locomem::memory {
namespace {

Status CheckDeadline(const CallOptions& opts) {
  if (opts.deadline && std::chrono::steady_clock::now() >= *opts.deadline) {
    return DeadlineExceeded("deadline expired before the memory call started");
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<MemoryBackend>> EmbeddedMemory::OpenScratch() {
  LOCOMEM_ASSIGN_OR_RETURN(auto mem, Open({}));
  return std::unique_ptr<MemoryBackend>(std::move(mem));
}

Result<std::unique_ptr<EmbeddedMemory>> EmbeddedMemory::Open(EmbeddedMemoryConfig config) {
  LOCOMEM_RETURN_IF_ERROR(ValidateStmConfig(config.stm));
  LOCOMEM_ASSIGN_OR_RETURN(auto ltm, LtmStore::Open(config.db_path, config.ltm));
  LOCOMEM_ASSIGN_OR_RETURN(auto stm, OpenStm(config.stm, config.ltm.postgres, std::move(config.clock)));
  return std::unique_ptr<EmbeddedMemory>(new EmbeddedMemory(std::move(stm), std::move(ltm)));
}

Status EmbeddedMemory::AppendStm(const std::string& session_id, const StmEntry& entry,
                                 const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  auto r = stm_->Append(session_id, entry);
  return r.ok() ? Status::Ok() : r.status();
}

Result<StmContext> EmbeddedMemory::GetStmContext(const std::string& session_id, std::optional<double> as_of,
                                                 const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  if (session_id.empty()) return InvalidArgument("session_id is empty");
  if (as_of && !std::isfinite(*as_of)) return InvalidArgument("as_of is not a finite number");
  return stm_->Context(session_id, as_of);
}

Result<bool> EmbeddedMemory::ClearSession(const std::string& session_id, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  if (session_id.empty()) return InvalidArgument("session_id is empty");
  return stm_->Clear(session_id);
}

Result<std::vector<SessionSummary>> EmbeddedMemory::ListSessions(const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return stm_->List();
}

Result<std::string> EmbeddedMemory::AddLtmEvent(const LtmEvent& event, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Add(event);
}

Result<std::vector<std::string>> EmbeddedMemory::AddLtmEvents(const std::vector<LtmEvent>& events,
                                                              const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->AddBatch(events);
}

Result<std::vector<LtmHit>> EmbeddedMemory::QueryLtm(const LtmQuery& query, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Query(query);
}

Result<MaintenanceReport> EmbeddedMemory::RunMaintenance(std::optional<double> as_of, const std::string& ns,
                                                         const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Maintain(as_of, ns);
}

Result<std::vector<NamespaceStats>> EmbeddedMemory::GetLtmStats(const std::string& ns,
                                                                const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Stats(ns);
}

Status EmbeddedMemory::DeleteLtmEvent(const std::string& id, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Delete(id);
}

Result<LtmEvent> EmbeddedMemory::LabelLtmEvent(const std::string& id, Mode confirmed_mode,
                                               const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Label(id, confirmed_mode);
}

Result<LtmEvent> EmbeddedMemory::GetLtmEvent(const std::string& id, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->Get(id);
}

Result<StoredModel> EmbeddedMemory::PutModel(const StoredModel& model, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->PutModel(model);
}

Result<StoredModel> EmbeddedMemory::GetModel(const std::string& ns, ModelKind kind, const CallOptions& opts) {
  LOCOMEM_RETURN_IF_ERROR(CheckDeadline(opts));
  return ltm_->GetModel(ns, kind);
}

}  // namespace locomem::memory
