// LtmStore: Open, loading the events and the vector indexes from SQLite, and
// the persisted HNSW graphs (hnsw_persist.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "hnsw_index.h"
#include "hnsw_persist.h"
#include "locomem/frame_set.h"
#include "locomem/memory/ltm_store.h"
#include "ltm_schema.h"
#include "sqlite_db.h"

namespace locomem::memory {
namespace {

// Vectors read from SQLite per AddMany call when filling an index.
constexpr std::size_t kFillChunk = 4096;
// Graph vectors compared with the database at load (spread over the rows).
constexpr std::size_t kVerifySamples = 16;
// Tolerance of that comparison: both sides are the same float normalisation.
constexpr float kVerifyTolerance = 1e-5F;

std::vector<std::int64_t> Sorted(const std::unordered_set<std::int64_t>& rows) {
  std::vector<std::int64_t> out(rows.begin(), rows.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Result<std::unique_ptr<LtmStore>> LtmStore::Open(const std::string& path, LtmConfig config) {
  LOCOMEM_RETURN_IF_ERROR(ValidateLtmConfig(config));
  if (path.empty()) return InvalidArgument("LTM database path is empty");
  // One process per database: a second one writing the same file would
  // interleave with this one's group commits and index state.
  LOCOMEM_ASSIGN_OR_RETURN(DatabaseLock lock, DatabaseLock::Acquire(path));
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
  store->lock_ = std::move(lock);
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
  {
    // Metadata first (no embeddings): the vectors are read per index below,
    // and not at all for an HNSW graph read back from its file.
    LOCOMEM_ASSIGN_OR_RETURN(
        auto stmt, db_->Prepare(std::string("SELECT ") + kEventColumns + " FROM events ORDER BY row"));
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
      if (!has) break;
      const std::int64_t row = stmt.ColumnInt(0);
      Row r;
      r.event = ReadEventColumns(stmt, &r.base_importance);
      LOCOMEM_ASSIGN_OR_RETURN(const std::vector<float> frame_set, stmt.ColumnFloats(kFrameSetColumn));
      if (Status s = ValidateFrameSet(frame_set, "frame_set"); !s.ok()) {
        return DataLoss("LTM database '" + path_ + "': event " + r.event.id + ": " + s.message());
      }
      r.frames = FrameCodes(frame_set);
      auto it = namespaces_.find(r.event.ns);
      if (it == namespaces_.end()) {
        return DataLoss("LTM database '" + path_ + "': event " + r.event.id + " names unknown namespace '" +
                        r.event.ns + "'");
      }
      Namespace& ns = it->second;
      ns.rows.insert(row);
      if (!ns.newest || r.event.timestamp > *ns.newest) ns.newest = r.event.timestamp;
      ids_[r.event.id] = row;
      rows_[row] = std::move(r);
    }
  }
  bool changed_graphs = false;
  for (auto& [name, ns] : namespaces_) {
    if (config_.index != IndexKind::kHnsw) {
      const auto all = Sorted(ns.rows);
      LOCOMEM_RETURN_IF_ERROR(FillIndexes(name, ns, &all, &all));
      continue;
    }
    std::vector<std::int64_t> text_missing, image_missing;
    LOCOMEM_RETURN_IF_ERROR(LoadGraph(name, ns, true, &text_missing));
    LOCOMEM_RETURN_IF_ERROR(LoadGraph(name, ns, false, &image_missing));
    const auto t = std::chrono::steady_clock::now();
    LOCOMEM_RETURN_IF_ERROR(FillIndexes(name, ns, &text_missing, &image_missing));
    const double fill_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    // Attribute the fill time to the two records just appended.
    for (auto it = graph_loads_.end() - 2; it != graph_loads_.end(); ++it) {
      it->seconds += it->added > 0 ? fill_s * static_cast<double>(it->added) /
                                         static_cast<double>(text_missing.size() + image_missing.size())
                                   : 0.0;
    }
    changed_graphs = changed_graphs || ns.graph_dirty;
  }
  if (changed_graphs) {
    // Best effort: a read-only directory only costs the same work next time.
    if (Status s = SaveGraphsLocked(); !s.ok()) {
      for (auto& g : graph_loads_) g.reason += (g.reason.empty() ? "" : "; ") + ("not saved: " + s.message());
    }
  }
  return Status::Ok();
}

Status LtmStore::LoadGraph(const std::string& name, Namespace& ns, bool text,
                           std::vector<std::int64_t>* missing) {
  const auto start = std::chrono::steady_clock::now();
  GraphLoad rec;
  rec.ns = name;
  rec.collection = text ? "text" : "image";
  const int dim = text ? ns.text_dim : ns.image_dim;
  std::unique_ptr<VectorIndex>& slot = text ? ns.text : ns.image;
  const auto all = Sorted(ns.rows);
  auto rebuild = [&](std::string reason) {
    rec.outcome = "built";
    rec.reason = std::move(reason);
    rec.added = all.size();
    slot = MakeVectorIndex(IndexKind::kHnsw, dim, config_.hnsw);
    *missing = all;
    ns.graph_dirty = true;
  };
  const bool persistent = config_.persist_hnsw && path_ != ":memory:";
  if (!persistent) {
    rebuild(config_.persist_hnsw ? "in-memory database" : "persist_hnsw is off");
  } else if (auto read = ReadGraphFiles(GraphDirectory(path_), name, rec.collection, dim, config_.hnsw);
             !read.ok()) {
    rebuild(read.status().message());
  } else {
    HnswIndex& graph = **read;
    // Labels of events deleted after the graph was written.
    std::vector<std::int64_t> extra;
    for (std::int64_t label : graph.live_labels()) {
      if (ns.rows.count(label) == 0) extra.push_back(label);
    }
    missing->clear();
    std::vector<std::int64_t> common;
    for (std::int64_t row : all) (graph.live_labels().count(row) != 0 ? common : *missing).push_back(row);
    // The graph must hold this database's vectors: compare a spread sample.
    std::string mismatch;
    if (!common.empty()) {
      LOCOMEM_ASSIGN_OR_RETURN(
          auto sel, db_->Prepare(std::string("SELECT ") + (text ? "text_embedding" : "image_embedding") +
                                 " FROM events WHERE row = ?"));
      const std::size_t step = std::max<std::size_t>(1, common.size() / kVerifySamples);
      for (std::size_t i = 0; i < common.size() && mismatch.empty(); i += step) {
        LOCOMEM_RETURN_IF_ERROR(sel.Bind(1, common[i]));
        LOCOMEM_ASSIGN_OR_RETURN(bool has, sel.Step());
        if (!has) return Internal("event row " + std::to_string(common[i]) + " vanished while loading");
        LOCOMEM_ASSIGN_OR_RETURN(auto stored, sel.ColumnFloats(0));
        sel.Reset();
        auto unit = NormalizeL2(stored, "stored embedding");
        auto in_graph = graph.StoredVector(common[i]);
        bool same = unit.ok() && in_graph.ok() && unit->size() == in_graph->size();
        for (std::size_t j = 0; same && j < unit->size(); ++j)
          same = std::fabs((*unit)[j] - (*in_graph)[j]) <= kVerifyTolerance;
        if (!same)
          mismatch = "graph vectors differ from the database (graph of another or rewritten database)";
      }
    }
    if (!mismatch.empty()) {
      rebuild(mismatch);
    } else {
      for (std::int64_t label : extra) LOCOMEM_RETURN_IF_ERROR(graph.Remove(label));
      rec.added = missing->size();
      rec.removed = extra.size();
      rec.outcome = rec.added == 0 && rec.removed == 0 ? "loaded" : "repaired";
      if (rec.outcome == "repaired") ns.graph_dirty = true;
      slot = std::move(*read);
    }
  }
  rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  graph_loads_.push_back(std::move(rec));
  return Status::Ok();
}

Status LtmStore::FillIndexes(const std::string& name, Namespace& ns,
                             const std::vector<std::int64_t>* text_rows,
                             const std::vector<std::int64_t>* image_rows) {
  if (text_rows->empty() && image_rows->empty()) return Status::Ok();
  const int threads = config_.build_threads > 0
                          ? config_.build_threads
                          : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  struct Pending {
    std::vector<std::int64_t> labels;
    std::vector<std::vector<float>> vectors;
  };
  Pending text, image;
  auto flush = [&](Pending& p, VectorIndex& index, const char* what, bool force) -> Status {
    if (p.labels.empty() || (!force && p.labels.size() < kFillChunk)) return Status::Ok();
    if (Status s = index.AddMany(p.labels, p.vectors, threads); !s.ok())
      return DataLoss(
          s.WithContext("LTM database '" + path_ + "', namespace '" + name + "' " + what).message());
    p.labels.clear();
    p.vectors.clear();
    return Status::Ok();
  };
  std::unordered_set<std::int64_t> want_text(text_rows->begin(), text_rows->end());
  std::unordered_set<std::int64_t> want_image(image_rows->begin(), image_rows->end());
  auto take = [&](std::int64_t row, const sqlite::Statement& s, int text_col, int image_col) -> Status {
    if (want_text.count(row) != 0) {
      LOCOMEM_ASSIGN_OR_RETURN(auto v, s.ColumnFloats(text_col));
      text.labels.push_back(row);
      text.vectors.push_back(std::move(v));
    }
    if (want_image.count(row) != 0) {
      LOCOMEM_ASSIGN_OR_RETURN(auto v, s.ColumnFloats(image_col));
      image.labels.push_back(row);
      image.vectors.push_back(std::move(v));
    }
    LOCOMEM_RETURN_IF_ERROR(flush(text, *ns.text, "text", false));
    return flush(image, *ns.image, "image", false);
  };
  const std::size_t wanted = std::max(want_text.size(), want_image.size());
  if (wanted * 8 >= ns.rows.size()) {
    // Many rows: one pass over the namespace.
    LOCOMEM_ASSIGN_OR_RETURN(auto stmt,
                             db_->Prepare("SELECT row, text_embedding, image_embedding FROM events "
                                          "WHERE namespace = ? ORDER BY row"));
    LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, std::string_view(name)));
    while (true) {
      LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
      if (!has) break;
      LOCOMEM_RETURN_IF_ERROR(take(stmt.ColumnInt(0), stmt, 1, 2));
    }
  } else {
    // A few rows (a stale graph): read just those.
    std::unordered_set<std::int64_t> rows = want_text;
    rows.insert(want_image.begin(), want_image.end());
    LOCOMEM_ASSIGN_OR_RETURN(
        auto stmt, db_->Prepare("SELECT text_embedding, image_embedding FROM events WHERE row = ?"));
    for (std::int64_t row : Sorted(rows)) {
      LOCOMEM_RETURN_IF_ERROR(stmt.Bind(1, row));
      LOCOMEM_ASSIGN_OR_RETURN(bool has, stmt.Step());
      if (!has) return Internal("event row " + std::to_string(row) + " vanished while loading");
      LOCOMEM_RETURN_IF_ERROR(take(row, stmt, 0, 1));
      stmt.Reset();
    }
  }
  LOCOMEM_RETURN_IF_ERROR(flush(text, *ns.text, "text", true));
  return flush(image, *ns.image, "image", true);
}

Status LtmStore::SaveGraphsLocked() {
  if (config_.index != IndexKind::kHnsw || !config_.persist_hnsw || path_ == ":memory:") return Status::Ok();
  const std::string dir = GraphDirectory(path_);
  for (auto& [name, ns] : namespaces_) {
    if (!ns.graph_dirty) continue;
    const auto* text = dynamic_cast<const HnswIndex*>(ns.text.get());
    const auto* image = dynamic_cast<const HnswIndex*>(ns.image.get());
    if (text == nullptr || image == nullptr) continue;
    LOCOMEM_RETURN_IF_ERROR(WriteGraphFiles(*text, dir, name, "text"));
    LOCOMEM_RETURN_IF_ERROR(WriteGraphFiles(*image, dir, name, "image"));
    ns.graph_dirty = false;
  }
  return Status::Ok();
}

}  // namespace locomem::memory
