// LtmStore: fitted models per namespace and kind (the models table).
#include <chrono>
#include <string_view>

#include "locomem/memory/ltm_store.h"
#include "sqlite_db.h"

namespace locomem::memory {
namespace {

double WallClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Result<StoredModel> LtmStore::PutModel(const StoredModel& model) {
  LOCOMEM_RETURN_IF_ERROR(ValidateModelForPut(model));
  StoredModel out;
  out.ns = model.ns;
  out.kind = model.kind;
  out.body = model.body;
  out.description = model.description;
  std::shared_lock state(state_mu_);  // keeps Close() out
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  std::lock_guard db_lock(db_mu_);
  // One transaction: the next version is read and written under the write
  // lock (BEGIN IMMEDIATE), so concurrent writers, in this process or
  // another, never get the same version.
  sqlite::Transaction txn(*db_);
  LOCOMEM_RETURN_IF_ERROR(txn.Begin());
  {
    LOCOMEM_ASSIGN_OR_RETURN(
        auto sel,
        db_->Prepare("SELECT COALESCE(MAX(version), 0) FROM models WHERE namespace = ? AND kind = ?"));
    LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, std::string_view(out.ns)));
    LOCOMEM_RETURN_IF_ERROR(sel.Bind(2, static_cast<std::int64_t>(out.kind)));
    LOCOMEM_ASSIGN_OR_RETURN(bool row, sel.Step());
    out.version = (row ? sel.ColumnInt(0) : 0) + 1;
  }
  out.id = ModelId(out.kind, out.version, out.body);
  out.created_at = WallClockSeconds();
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto ins, db_->Prepare("INSERT INTO models(namespace, kind, version, id, body, "
                                                    "description, created_at) VALUES (?,?,?,?,?,?,?)"));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(out.ns)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, static_cast<std::int64_t>(out.kind)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, out.version));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(4, std::string_view(out.id)));
    LOCOMEM_RETURN_IF_ERROR(ins.BindBytes(5, out.body));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(6, std::string_view(out.description)));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(7, out.created_at));
    LOCOMEM_RETURN_IF_ERROR(ins.Run());
  }
  LOCOMEM_RETURN_IF_ERROR(txn.Commit());
  return out;
}

Result<StoredModel> LtmStore::GetModel(const std::string& ns, ModelKind kind) const {
  LOCOMEM_RETURN_IF_ERROR(ValidateModelKey(ns, kind));
  std::shared_lock state(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  std::lock_guard db_lock(db_mu_);
  LOCOMEM_ASSIGN_OR_RETURN(auto sel,
                           db_->Prepare("SELECT version, id, body, description, created_at FROM models "
                                        "WHERE namespace = ? AND kind = ? ORDER BY version DESC LIMIT 1"));
  LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, std::string_view(ns)));
  LOCOMEM_RETURN_IF_ERROR(sel.Bind(2, static_cast<std::int64_t>(kind)));
  LOCOMEM_ASSIGN_OR_RETURN(bool row, sel.Step());
  if (!row) {
    return NotFound("no " + std::string(ModelKindName(kind)) + " model is stored for namespace '" + ns + "'");
  }
  StoredModel out;
  out.ns = ns;
  out.kind = kind;
  out.version = sel.ColumnInt(0);
  out.id = sel.ColumnText(1);
  out.body = sel.ColumnBytes(2);
  out.description = sel.ColumnText(3);
  out.created_at = sel.ColumnDouble(4);
  return out;
}

}  // namespace locomem::memory
