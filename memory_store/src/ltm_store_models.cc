// LtmStore: fitted models per namespace and kind (the models table).
// The version and id are assigned by the system of record, in the
// transaction that stores the model (ltm_records.h).
#include <chrono>

#include "locomem/memory/ltm_store.h"

namespace locomem::memory {
namespace {

double WallClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Result<StoredModel> LtmStore::PutModel(const StoredModel& model) {
  LOCOMEM_RETURN_IF_ERROR(ValidateModelForPut(model));
  StoredModel in;
  in.ns = model.ns;
  in.kind = model.kind;
  in.body = model.body;
  in.description = model.description;
  in.created_at = WallClockSeconds();
  std::shared_lock state(state_mu_);  // keeps Close() out
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  std::lock_guard db_lock(db_mu_);
  return records_->PutModel(in);
}

Result<StoredModel> LtmStore::GetModel(const std::string& ns, ModelKind kind) const {
  LOCOMEM_RETURN_IF_ERROR(ValidateModelKey(ns, kind));
  std::shared_lock state(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  std::lock_guard db_lock(db_mu_);
  return records_->GetModel(ns, kind);
}

}  // namespace locomem::memory
