// LtmStore: opening, loading, adding, deleting, labelling and reading events.
// Retrieval and maintenance live in ltm_store_query.cc.
#include "locomem/memory/ltm_store.h"

#include <cmath>
#include <cstdio>
#include <string_view>

#include "locomem/frame_set.h"

namespace locomem::memory {
namespace {

constexpr std::size_t kMaxDimension = 65536;
constexpr std::size_t kMaxIdLength = 128;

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

}  // namespace

LtmStore::LtmStore(LtmConfig config, std::unique_ptr<LtmRecords> records)
    : path_(records->name()),
      config_(std::move(config)),
      records_(std::move(records)),
      id_rng_(std::random_device{}()) {}

LtmStore::~LtmStore() {
  (void)Close();
}

Status LtmStore::CheckOpenLocked() const {
  if (!records_->is_open()) return Unavailable("LTM store '" + path_ + "' is closed");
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
  LOCOMEM_RETURN_IF_ERROR(CheckNormalizable(e.text_embedding, at + ": text_embedding"));
  LOCOMEM_RETURN_IF_ERROR(CheckNormalizable(e.image_embedding, at + ": image_embedding"));
  LOCOMEM_RETURN_IF_ERROR(ValidateFrameSet(e.frame_set, at + ": frame_set"));
  const auto source = static_cast<int>(e.label_source);
  if (source < 0 || source > 2)
    return InvalidArgument(at + ": label_source " + std::to_string(source) + " is unknown");
  return Status::Ok();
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
    ns.graph_dirty = true;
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
    LOCOMEM_RETURN_IF_ERROR(records_->ApplyMaintenance({}, {row}));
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
    LOCOMEM_RETURN_IF_ERROR(records_->SetLabel(it->second, confirmed_mode, category));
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
  auto row = records_->ReadEvent(it->second);
  if (!row.ok() && row.status().code() == StatusCode::kNotFound) {
    if (records_->logs_changes()) {
      return NotFound("no LTM event with id '" + id + "' (deleted by another store)");
    }
    return Internal("event '" + id + "' is indexed but missing from the database");
  }
  if (!row.ok()) return row.status();
  return std::move(row->event);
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

std::vector<std::string> LtmStore::Namespaces() const {
  std::shared_lock lock(state_mu_);
  std::vector<std::string> out;
  for (const auto& [name, space] : namespaces_) out.push_back(name);
  return out;
}

Status LtmStore::Close() {
  stop_follow_.store(true);
  if (follower_.joinable()) follower_.join();  // before the locks it takes
  std::unique_lock lock(state_mu_);
  std::lock_guard db_lock(db_mu_);
  if (!records_->is_open()) return Status::Ok();
  // Graphs first: they are derived data, a failure to write them must not
  // keep the database open.
  Status graphs = SaveGraphsLocked();
  Status s = records_->Close();
  return s.ok() ? graphs : s;
}

}  // namespace locomem::memory
