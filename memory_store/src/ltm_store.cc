// LtmStore: opening, loading, adding, deleting, labelling and reading events.
// Retrieval and maintenance live in ltm_store_query.cc.
#include "locomem/memory/ltm_store.h"

#include <cmath>
#include <cstdio>
#include <string_view>

#include "ltm_schema.h"
#include "sqlite_db.h"

namespace locomem::memory {
namespace {

constexpr std::size_t kMaxDimension = 65536;
constexpr std::size_t kMaxIdLength = 128;

constexpr const char* kEventColumns =
    "row, id, namespace, session_id, mode, confirmed_mode, category, confidence, vagueness, discrepancy, "
    "importance_score, command, summary, timestamp, base_importance, last_reinforced, importance, "
    "access_count";

bool ValidMode(Mode m) {
  const int v = static_cast<int>(m);
  return v >= 1 && v <= kModeCount;
}

Status CheckScore(double v, const char* name, std::size_t index) {
  if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
    return InvalidArgument("event " + std::to_string(index) + ": scores." + name +
                           " must be in [0, 1], got " + std::to_string(v));
  }
  return Status::Ok();
}

/// Reads the metadata columns (kEventColumns order) into an event.
LtmEvent ReadEvent(const sqlite::Statement& s, double* base_importance) {
  LtmEvent e;
  e.id = s.ColumnText(1);
  e.ns = s.ColumnText(2);
  e.session_id = s.ColumnText(3);
  e.mode = static_cast<Mode>(s.ColumnInt(4));
  if (!s.ColumnIsNull(5)) e.confirmed_mode = static_cast<Mode>(s.ColumnInt(5));
  e.category = static_cast<LtmCategory>(s.ColumnInt(6));
  e.scores.confidence = s.ColumnDouble(7);
  e.scores.vagueness = s.ColumnDouble(8);
  e.scores.discrepancy = s.ColumnDouble(9);
  e.scores.importance = s.ColumnDouble(10);
  e.command = s.ColumnText(11);
  e.summary = s.ColumnText(12);
  e.timestamp = s.ColumnDouble(13);
  *base_importance = s.ColumnDouble(14);
  e.last_reinforced = s.ColumnDouble(15);
  e.importance = s.ColumnDouble(16);
  e.access_count = s.ColumnInt(17);
  return e;
}

}  // namespace

LtmStore::LtmStore(std::string path, LtmConfig config, std::unique_ptr<sqlite::Database> db)
    : path_(std::move(path)),
      config_(std::move(config)),
      db_(std::move(db)),
      id_rng_(std::random_device{}()) {}

LtmStore::~LtmStore() {
  (void)Close();
}

Result<std::unique_ptr<LtmStore>> LtmStore::Open(const std::string& path, LtmConfig config) {
  LOCOMEM_RETURN_IF_ERROR(ValidateLtmConfig(config));
  if (path.empty()) return InvalidArgument("LTM database path is empty");
  LOCOMEM_ASSIGN_OR_RETURN(auto db, sqlite::Database::Open(path));
  auto dbp = std::make_unique<sqlite::Database>(std::move(db));
  LOCOMEM_RETURN_IF_ERROR(dbp->Exec("PRAGMA busy_timeout=" + std::to_string(config.busy_timeout_ms)));
  // WAL: readers never block the writer and a commit is one append to the
  // log. Checked by querying the mode back (":memory:" reports "memory").
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt, dbp->Prepare("PRAGMA journal_mode=WAL"));
    auto row = stmt.Step();
    if (!row.ok()) return row.status().WithContext("LTM database '" + path + "'");
    const std::string mode = *row ? stmt.ColumnText(0) : "";
    if (mode != "wal" && mode != "memory") {
      return FailedPrecondition("LTM database '" + path + "' could not switch to WAL (journal_mode=" + mode +
                                ")");
    }
  }
  LOCOMEM_RETURN_IF_ERROR(
      dbp->Exec(config.sync == SyncMode::kFull ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL"));
  LOCOMEM_RETURN_IF_ERROR(dbp->Exec("PRAGMA foreign_keys=ON"));
  LOCOMEM_RETURN_IF_ERROR(EnsureLtmSchema(*dbp, path));
  std::unique_ptr<LtmStore> store(new LtmStore(path, std::move(config), std::move(dbp)));
  LOCOMEM_RETURN_IF_ERROR(store->LoadAll());
  return store;
}

LtmStore::Namespace& LtmStore::EnsureNamespace(const std::string& ns, int text_dim, int image_dim) {
  auto [it, inserted] = namespaces_.try_emplace(ns);
  if (inserted) {
    it->second.text_dim = text_dim;
    it->second.image_dim = image_dim;
    it->second.text = MakeVectorIndex(config_.index, text_dim, config_.hnsw);
    it->second.image = MakeVectorIndex(config_.index, image_dim, config_.hnsw);
  }
  return it->second;
}

Status LtmStore::LoadAll() {
  std::unique_lock lock(state_mu_);
  std::lock_guard db_lock(db_mu_);
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt, db_->Prepare("SELECT name, text_dim, image_dim FROM namespaces"));
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      EnsureNamespace(stmt.ColumnText(0), static_cast<int>(stmt.ColumnInt(1)),
                      static_cast<int>(stmt.ColumnInt(2)));
    }
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto stmt,
                           db_->Prepare(std::string("SELECT ") + kEventColumns +
                                        ", text_embedding, image_embedding FROM events ORDER BY row"));
  while (true) {
    LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
    if (!has) break;
    const std::int64_t row = stmt.ColumnInt(0);
    Row r;
    r.event = ReadEvent(stmt, &r.base_importance);
    LOCOMEM_ASSIGN_OR_RETURN(auto text, stmt.ColumnFloats(18));
    LOCOMEM_ASSIGN_OR_RETURN(auto image, stmt.ColumnFloats(19));
    auto it = namespaces_.find(r.event.ns);
    if (it == namespaces_.end()) {
      return DataLoss("LTM database '" + path_ + "': event " + r.event.id + " names unknown namespace '" +
                      r.event.ns + "'");
    }
    Namespace& ns = it->second;
    const std::string where = "LTM database '" + path_ + "', event " + r.event.id;
    if (Status s = ns.text->Add(row, text); !s.ok())
      return DataLoss(s.WithContext(where + " text").message());
    if (Status s = ns.image->Add(row, image); !s.ok())
      return DataLoss(s.WithContext(where + " image").message());
    ns.rows.insert(row);
    if (!ns.newest || r.event.timestamp > *ns.newest) ns.newest = r.event.timestamp;
    ids_[r.event.id] = row;
    rows_[row] = std::move(r);
  }
  return Status::Ok();
}

Status LtmStore::CheckOpenLocked() const {
  if (db_ == nullptr || db_->handle() == nullptr) return Unavailable("LTM store '" + path_ + "' is closed");
  return Status::Ok();
}

Status LtmStore::ValidateEvent(const LtmEvent& e, std::size_t index) const {
  const std::string at = "event " + std::to_string(index);
  if (e.id.size() > kMaxIdLength) return InvalidArgument(at + ": id is longer than 128 characters");
  for (char c : e.id) {
    if (static_cast<unsigned char>(c) < 0x20)
      return InvalidArgument(at + ": id contains a control character");
  }
  if (!ValidMode(e.mode))
    return InvalidArgument(at + ": mode " + std::to_string(static_cast<int>(e.mode)) +
                           " is not one of the 12 locomotion modes");
  if (e.confirmed_mode && !ValidMode(*e.confirmed_mode)) {
    return InvalidArgument(at + ": confirmed_mode is not one of the 12 locomotion modes");
  }
  if (!std::isfinite(e.timestamp)) return InvalidArgument(at + ": timestamp is not a finite number");
  LOCOMEM_RETURN_IF_ERROR(CheckScore(e.scores.confidence, "confidence", index));
  LOCOMEM_RETURN_IF_ERROR(CheckScore(e.scores.vagueness, "vagueness", index));
  LOCOMEM_RETURN_IF_ERROR(CheckScore(e.scores.discrepancy, "discrepancy", index));
  LOCOMEM_RETURN_IF_ERROR(CheckScore(e.scores.importance, "importance", index));
  if (e.text_embedding.size() > kMaxDimension || e.image_embedding.size() > kMaxDimension) {
    return InvalidArgument(at + ": embeddings are limited to 65536 dimensions");
  }
  if (auto r = NormalizeL2(e.text_embedding, at + ": text_embedding"); !r.ok()) return r.status();
  if (auto r = NormalizeL2(e.image_embedding, at + ": image_embedding"); !r.ok()) return r.status();
  return Status::Ok();
}

std::string LtmStore::NewIdLocked() {
  while (true) {
    char buf[24];
    std::snprintf(buf, sizeof(buf), "ev-%016llx", static_cast<unsigned long long>(id_rng_()));
    if (ids_.count(buf) == 0) return buf;
  }
}

Result<std::string> LtmStore::Add(const LtmEvent& event) {
  LOCOMEM_ASSIGN_OR_RETURN(auto ids, AddBatch({event}));
  return ids.front();
}

Result<std::vector<std::string>> LtmStore::AddBatch(const std::vector<LtmEvent>& events) {
  if (events.empty()) return InvalidArgument("no events to add");
  for (std::size_t i = 0; i < events.size(); ++i) LOCOMEM_RETURN_IF_ERROR(ValidateEvent(events[i], i));

  std::unique_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  // Resolve ids, namespaces and dimensions for the whole batch before writing.
  std::vector<LtmEvent> prepared;
  prepared.reserve(events.size());
  std::map<std::string, std::pair<int, int>> new_namespaces;
  std::unordered_set<std::string> batch_ids;
  for (std::size_t i = 0; i < events.size(); ++i) {
    LtmEvent e = events[i];
    e.text_embedding.clear();
    e.image_embedding.clear();
    if (e.ns.empty()) e.ns = kDefaultNamespace;
    const int tdim = static_cast<int>(events[i].text_embedding.size());
    const int idim = static_cast<int>(events[i].image_embedding.size());
    std::pair<int, int> dims{tdim, idim};
    if (auto it = namespaces_.find(e.ns); it != namespaces_.end()) {
      dims = {it->second.text_dim, it->second.image_dim};
    } else if (auto nit = new_namespaces.find(e.ns); nit != new_namespaces.end()) {
      dims = nit->second;
    } else {
      new_namespaces[e.ns] = dims;
    }
    if (dims.first != tdim || dims.second != idim) {
      return InvalidArgument("event " + std::to_string(i) + ": namespace '" + e.ns + "' holds " +
                             std::to_string(dims.first) + "-d text and " + std::to_string(dims.second) +
                             "-d image embeddings, got " + std::to_string(tdim) + "-d and " +
                             std::to_string(idim) + "-d");
    }
    if (e.id.empty()) {
      do e.id = NewIdLocked();
      while (batch_ids.count(e.id) != 0);
    } else if (ids_.count(e.id) != 0 || batch_ids.count(e.id) != 0) {
      return Status(StatusCode::kAlreadyExists,
                    "event " + std::to_string(i) + ": id '" + e.id + "' already exists");
    }
    batch_ids.insert(e.id);
    e.category = CategoryOf(e.effective_mode());
    e.importance = e.scores.importance;
    e.last_reinforced = e.timestamp;
    e.access_count = 0;
    prepared.push_back(std::move(e));
  }

  std::vector<std::int64_t> rows;
  {
    std::lock_guard db_lock(db_mu_);
    sqlite::Transaction txn(*db_);
    LOCOMEM_RETURN_IF_ERROR(txn.Begin());
    if (!new_namespaces.empty()) {
      LOCOMEM_ASSIGN_OR_RETURN(
          auto ins, db_->Prepare("INSERT INTO namespaces(name, text_dim, image_dim) VALUES (?, ?, ?)"));
      for (const auto& [name, dims] : new_namespaces) {
        LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(name)));
        LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, static_cast<std::int64_t>(dims.first)));
        LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, static_cast<std::int64_t>(dims.second)));
        LOCOMEM_RETURN_IF_ERROR(ins.Run());
      }
    }
    LOCOMEM_ASSIGN_OR_RETURN(
        auto ins,
        db_->Prepare("INSERT INTO events(id, namespace, session_id, mode, confirmed_mode, category, "
                     "confidence, vagueness, discrepancy, importance_score, command, summary, timestamp, "
                     "base_importance, last_reinforced, importance, access_count, text_embedding, "
                     "image_embedding) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,0,?,?)"));
    for (std::size_t i = 0; i < prepared.size(); ++i) {
      const LtmEvent& e = prepared[i];
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(1, std::string_view(e.id)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(2, std::string_view(e.ns)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(3, std::string_view(e.session_id)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(4, static_cast<std::int64_t>(e.mode)));
      if (e.confirmed_mode) {
        LOCOMEM_RETURN_IF_ERROR(ins.Bind(5, static_cast<std::int64_t>(*e.confirmed_mode)));
      } else {
        LOCOMEM_RETURN_IF_ERROR(ins.BindNull(5));
      }
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(6, static_cast<std::int64_t>(e.category)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(7, e.scores.confidence));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(8, e.scores.vagueness));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(9, e.scores.discrepancy));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(10, e.scores.importance));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(11, std::string_view(e.command)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(12, std::string_view(e.summary)));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(13, e.timestamp));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(14, e.importance));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(15, e.last_reinforced));
      LOCOMEM_RETURN_IF_ERROR(ins.Bind(16, e.importance));
      LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(17, events[i].text_embedding));
      LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(18, events[i].image_embedding));
      LOCOMEM_RETURN_IF_ERROR(ins.Run());
      rows.push_back(db_->LastInsertRowId());
    }
    LOCOMEM_RETURN_IF_ERROR(txn.Commit());
  }

  // Committed: now mirror into memory. Index adds cannot fail on validated
  // input except for allocation failures inside hnswlib.
  std::vector<std::string> ids;
  ids.reserve(prepared.size());
  Status index_status;
  for (std::size_t i = 0; i < prepared.size(); ++i) {
    LtmEvent& e = prepared[i];
    const auto& dims = namespaces_.count(e.ns) ? std::pair<int, int>{0, 0} : new_namespaces[e.ns];
    Namespace& ns = EnsureNamespace(e.ns, dims.first, dims.second);
    if (Status s = ns.text->Add(rows[i], events[i].text_embedding); !s.ok() && index_status.ok())
      index_status = s;
    if (Status s = ns.image->Add(rows[i], events[i].image_embedding); !s.ok() && index_status.ok())
      index_status = s;
    ns.rows.insert(rows[i]);
    if (!ns.newest || e.timestamp > *ns.newest) ns.newest = e.timestamp;
    ids_[e.id] = rows[i];
    ids.push_back(e.id);
    Row r;
    r.base_importance = e.importance;
    r.event = std::move(e);
    rows_[rows[i]] = std::move(r);
  }
  if (!index_status.ok()) {
    return Internal("events were stored but not all could be indexed (they will be after a restart): " +
                    index_status.message());
  }
  return ids;
}

void LtmStore::RemoveRowLocked(std::int64_t row) {
  auto it = rows_.find(row);
  if (it == rows_.end()) return;
  auto nit = namespaces_.find(it->second.event.ns);
  if (nit != namespaces_.end()) {
    Namespace& ns = nit->second;
    (void)ns.text->Remove(row);
    (void)ns.image->Remove(row);
    ns.rows.erase(row);
    if (ns.newest && it->second.event.timestamp >= *ns.newest) {
      ns.newest.reset();
      for (std::int64_t r : ns.rows) {
        const double t = rows_[r].event.timestamp;
        if (!ns.newest || t > *ns.newest) ns.newest = t;
      }
    }
  }
  ids_.erase(it->second.event.id);
  rows_.erase(it);
}

Status LtmStore::Delete(const std::string& id) {
  std::unique_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  auto it = ids_.find(id);
  if (it == ids_.end()) return NotFound("no LTM event with id '" + id + "'");
  const std::int64_t row = it->second;
  {
    std::lock_guard db_lock(db_mu_);
    LOCOMEM_ASSIGN_OR_RETURN(auto del, db_->Prepare("DELETE FROM events WHERE row = ?"));
    LOCOMEM_RETURN_IF_ERROR(del.Bind(1, row));
    LOCOMEM_RETURN_IF_ERROR(del.Run());
  }
  RemoveRowLocked(row);
  return Status::Ok();
}

Result<LtmEvent> LtmStore::Label(const std::string& id, Mode confirmed_mode) {
  if (!ValidMode(confirmed_mode)) {
    return InvalidArgument("confirmed mode " + std::to_string(static_cast<int>(confirmed_mode)) +
                           " is not one of the 12 locomotion modes");
  }
  std::unique_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  auto it = ids_.find(id);
  if (it == ids_.end()) return NotFound("no LTM event with id '" + id + "'");
  Row& row = rows_[it->second];
  const LtmCategory category = CategoryOf(confirmed_mode);
  {
    std::lock_guard db_lock(db_mu_);
    LOCOMEM_ASSIGN_OR_RETURN(
        auto upd, db_->Prepare("UPDATE events SET confirmed_mode = ?, category = ? WHERE row = ?"));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(1, static_cast<std::int64_t>(confirmed_mode)));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(2, static_cast<std::int64_t>(category)));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(3, it->second));
    LOCOMEM_RETURN_IF_ERROR(upd.Run());
  }
  row.event.confirmed_mode = confirmed_mode;
  row.event.category = category;
  return row.event;
}

Result<LtmEvent> LtmStore::Get(const std::string& id) const {
  std::shared_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  auto it = ids_.find(id);
  if (it == ids_.end()) return NotFound("no LTM event with id '" + id + "'");
  std::lock_guard db_lock(db_mu_);
  LOCOMEM_ASSIGN_OR_RETURN(auto sel,
                           db_->Prepare(std::string("SELECT ") + kEventColumns +
                                        ", text_embedding, image_embedding FROM events WHERE row = ?"));
  LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, it->second));
  LOCOMEM_ASSIGN_OR_RETURN(bool has, sel.Step());
  if (!has) return Internal("event '" + id + "' is indexed but missing from the database");
  double base = 0;
  LtmEvent e = ReadEvent(sel, &base);
  LOCOMEM_ASSIGN_OR_RETURN(e.text_embedding, sel.ColumnFloats(18));
  LOCOMEM_ASSIGN_OR_RETURN(e.image_embedding, sel.ColumnFloats(19));
  return e;
}

Result<std::vector<NamespaceStats>> LtmStore::Stats(const std::string& ns) const {
  std::shared_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  std::vector<NamespaceStats> out;
  for (const auto& [name, space] : namespaces_) {
    if (!ns.empty() && name != ns) continue;
    NamespaceStats s;
    s.ns = name;
    s.dimension = space.text_dim;
    double sum = 0.0;
    for (std::int64_t r : space.rows) {
      const LtmEvent& e = rows_.at(r).event;
      ++s.events;
      if (e.category == LtmCategory::kSafetyCritical) ++s.safety_critical;
      if (e.confirmed_mode) ++s.labelled;
      sum += e.importance;
    }
    s.mean_importance = s.events > 0 ? sum / static_cast<double>(s.events) : 0.0;
    out.push_back(std::move(s));
  }
  if (!ns.empty() && out.empty()) return NotFound("no LTM namespace '" + ns + "'");
  return out;
}

std::optional<double> LtmStore::NewestTimestamp(const std::string& ns) const {
  std::shared_lock lock(state_mu_);
  auto it = namespaces_.find(ns.empty() ? std::string(kDefaultNamespace) : ns);
  return it == namespaces_.end() ? std::nullopt : it->second.newest;
}

std::vector<std::string> LtmStore::Namespaces() const {
  std::shared_lock lock(state_mu_);
  std::vector<std::string> out;
  for (const auto& [name, space] : namespaces_) out.push_back(name);
  return out;
}

Status LtmStore::Close() {
  std::unique_lock lock(state_mu_);
  std::lock_guard db_lock(db_mu_);
  if (db_ == nullptr) return Status::Ok();
  Status s = db_->Close();
  db_.reset();
  return s;
}

}  // namespace locomem::memory
