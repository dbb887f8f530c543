// LtmStore: Open, loading the events and the vector indexes from the system
// of record (ltm_records.h), and the persisted HNSW graphs (hnsw_persist.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "hnsw_index.h"
#include "hnsw_persist.h"
#include "locomem/frame_set.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/memory/postgres_records.h"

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
  std::unique_ptr<LtmRecords> records;
  if (config.store == StoreKind::kPostgres) {
    LOCOMEM_ASSIGN_OR_RETURN(records, OpenPostgresRecords(config.postgres));
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(records, OpenSqliteRecords(path, config));
  }
  return Open(std::move(records), std::move(config));
}

Result<std::unique_ptr<LtmStore>> LtmStore::Open(std::unique_ptr<LtmRecords> records, LtmConfig config) {
  LOCOMEM_RETURN_IF_ERROR(ValidateLtmConfig(config));
  if (records == nullptr) return InvalidArgument("no LTM system of record");
  std::unique_ptr<LtmStore> store(new LtmStore(std::move(config), std::move(records)));
  LOCOMEM_RETURN_IF_ERROR(store->LoadAll());
  if (store->records_->logs_changes()) {
    store->caught_up_ns_.store(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count());
    store->follower_ = std::thread([s = store.get()] { s->Follow(); });
  }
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
  // The change log's position before the events are read: changes
  // committed while they are read are applied again by CatchUp (harmless).
  if (records_->logs_changes()) {
    LOCOMEM_ASSIGN_OR_RETURN(applied_seq_, records_->LatestChange());
  }
  {
    LOCOMEM_ASSIGN_OR_RETURN(auto names, records_->Namespaces());
    for (const auto& n : names) EnsureNamespace(n.name, n.text_dim, n.image_dim);
  }
  // Metadata first (no embeddings): the vectors are read per index below,
  // and not at all for an HNSW graph read back from its file.
  LOCOMEM_RETURN_IF_ERROR(records_->ScanEvents("", false, [&](RecordRow&& rec) -> Status {
    Row r;
    r.base_importance = rec.base_importance;
    if (Status s = ValidateFrameSet(rec.event.frame_set, "frame_set"); !s.ok()) {
      return DataLoss("LTM database '" + path_ + "': event " + rec.event.id + ": " + s.message());
    }
    r.frames = FrameCodes(rec.event.frame_set);
    rec.event.frame_set.clear();
    r.event = std::move(rec.event);
    auto it = namespaces_.find(r.event.ns);
    if (it == namespaces_.end()) {
      return DataLoss("LTM database '" + path_ + "': event " + r.event.id + " names unknown namespace '" +
                      r.event.ns + "'");
    }
    Namespace& ns = it->second;
    ns.rows.insert(rec.row);
    if (!ns.newest || r.event.timestamp > *ns.newest) ns.newest = r.event.timestamp;
    ids_[r.event.id] = rec.row;
    rows_[rec.row] = std::move(r);
    return Status::Ok();
  }));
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
  const auto file = records_->file_path();
  const bool persistent = config_.persist_hnsw && file.has_value();
  if (!persistent) {
    rebuild(!config_.persist_hnsw                      ? "persist_hnsw is off"
            : records_->kind() == StoreKind::kPostgres ? "built from PostgreSQL at every open"
                                                       : "in-memory database");
  } else if (auto read = ReadGraphFiles(GraphDirectory(*file), name, rec.collection, dim, config_.hnsw);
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
      std::vector<std::int64_t> samples;
      const std::size_t step = std::max<std::size_t>(1, common.size() / kVerifySamples);
      for (std::size_t i = 0; i < common.size(); i += step) samples.push_back(common[i]);
      LOCOMEM_RETURN_IF_ERROR(records_->ScanEmbeddings(
          name, &samples,
          [&](std::int64_t row, std::vector<float>&& text_vec, std::vector<float>&& image_vec) -> Status {
            if (!mismatch.empty()) return Status::Ok();
            auto unit = NormalizeL2(text ? text_vec : image_vec, "stored embedding");
            auto in_graph = graph.StoredVector(row);
            bool same = unit.ok() && in_graph.ok() && unit->size() == in_graph->size();
            for (std::size_t j = 0; same && j < unit->size(); ++j)
              same = std::fabs((*unit)[j] - (*in_graph)[j]) <= kVerifyTolerance;
            if (!same)
              mismatch = "graph vectors differ from the database (graph of another or rewritten database)";
            return Status::Ok();
          }));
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
  auto take = [&](std::int64_t row, std::vector<float>&& text_vec, std::vector<float>&& image_vec) -> Status {
    if (want_text.count(row) != 0) {
      text.labels.push_back(row);
      text.vectors.push_back(std::move(text_vec));
    }
    if (want_image.count(row) != 0) {
      image.labels.push_back(row);
      image.vectors.push_back(std::move(image_vec));
    }
    LOCOMEM_RETURN_IF_ERROR(flush(text, *ns.text, "text", false));
    return flush(image, *ns.image, "image", false);
  };
  const std::size_t wanted = std::max(want_text.size(), want_image.size());
  if (wanted * 8 >= ns.rows.size()) {
    // Many rows: one pass over the namespace.
    LOCOMEM_RETURN_IF_ERROR(records_->ScanEmbeddings(name, nullptr, take));
  } else {
    // A few rows (a stale graph): read just those.
    std::unordered_set<std::int64_t> rows = want_text;
    rows.insert(want_image.begin(), want_image.end());
    const auto sorted = Sorted(rows);
    LOCOMEM_RETURN_IF_ERROR(records_->ScanEmbeddings(name, &sorted, take));
  }
  LOCOMEM_RETURN_IF_ERROR(flush(text, *ns.text, "text", true));
  return flush(image, *ns.image, "image", true);
}

Status LtmStore::SaveGraphsLocked() {
  const auto file = records_->file_path();
  if (config_.index != IndexKind::kHnsw || !config_.persist_hnsw || !file) return Status::Ok();
  const std::string dir = GraphDirectory(*file);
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
