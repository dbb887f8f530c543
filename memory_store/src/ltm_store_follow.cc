// LtmStore: following the writes other stores commit to a shared database
// (PostgreSQL's change log, ltm_records.h).
#include "locomem/memory/ltm_store.h"

namespace locomem::memory {
namespace {

// Changes read per statement.
constexpr int kChangePage = 1024;
// The follower's longest wait for a notification: a missed one delays a
// change by at most this long (and Close() waits at most this long).
constexpr std::chrono::milliseconds kFollowWait(250);

}  // namespace

std::int64_t LtmStore::applied_sequence() const {
  std::shared_lock lock(state_mu_);
  return applied_seq_;
}

void LtmStore::Follow() {
  while (!stop_follow_.load()) {
    auto woke = records_->WaitForChanges(kFollowWait);
    if (stop_follow_.load()) break;
    if (!woke.ok()) {
      // The server is away: retry the connection after a pause.
      std::this_thread::sleep_for(kFollowWait);
      continue;
    }
    // After a notification, a reconnect or a timeout alike: the change log
    // is the truth, notifications only shorten the wait.
    (void)CatchUp();
  }
}

std::optional<double> LtmStore::follow_lag_seconds() const {
  if (!records_->logs_changes()) return std::nullopt;
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  const auto lag = std::chrono::nanoseconds(
      std::chrono::duration_cast<std::chrono::nanoseconds>(now).count() - caught_up_ns_.load());
  return std::chrono::duration<double>(lag).count();
}

Status LtmStore::CatchUp() {
  if (!records_->logs_changes()) return Status::Ok();
  const auto started = std::chrono::steady_clock::now().time_since_epoch();
  Status s = CatchUpOnce();
  // Caught up with everything committed before this call started.
  if (s.ok()) caught_up_ns_.store(std::chrono::duration_cast<std::chrono::nanoseconds>(started).count());
  return s;
}

Status LtmStore::CatchUpOnce() {
  std::lock_guard serial(catch_up_mu_);
  std::int64_t from = 0;
  {
    std::shared_lock state(state_mu_);
    LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
    from = applied_seq_;
  }
  {
    // Nothing new (the common case): no exclusive lock, queries go on.
    std::lock_guard db_lock(db_mu_);
    LOCOMEM_ASSIGN_OR_RETURN(auto probe, records_->ChangesSince(from, 1));
    if (probe.empty()) return Status::Ok();
  }
  std::unique_lock state(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  while (true) {
    std::vector<RecordChange> changes;
    {
      std::lock_guard db_lock(db_mu_);
      LOCOMEM_ASSIGN_OR_RETURN(changes, records_->ChangesSince(applied_seq_, kChangePage));
    }
    if (changes.empty()) return Status::Ok();
    // The last change of each row decides: deleted, or read as it is now.
    std::map<std::int64_t, RecordChange::Op> last;
    for (const auto& c : changes) last[c.row] = c.op;
    std::vector<std::int64_t> upserts;
    for (const auto& [row, op] : last) {
      if (op == RecordChange::Op::kDelete) {
        RemoveRowLocked(row);
      } else {
        upserts.push_back(row);
      }
    }
    {
      std::lock_guard db_lock(db_mu_);
      LOCOMEM_RETURN_IF_ERROR(records_->ReadEvents(upserts, [&](RecordRow&& r) {
        ApplyRecordLocked(std::move(r));
        return Status::Ok();
      }));
    }
    applied_seq_ = changes.back().seq;
    if (changes.size() < static_cast<std::size_t>(kChangePage)) return Status::Ok();
  }
}

void LtmStore::ApplyRecordLocked(RecordRow&& record) {
  if (auto it = rows_.find(record.row); it != rows_.end()) {
    // Known: only metadata changes (label, importance, access count).
    Row& row = it->second;
    if (inflight_access_.count(record.row) != 0) {
      // This store's reinforcement is ahead of the database: keep it.
      record.base_importance = row.base_importance;
      record.event.access_count = row.event.access_count;
      record.event.last_reinforced = row.event.last_reinforced;
      record.event.importance = row.event.importance;
    }
    row.base_importance = record.base_importance;
    row.frames = FrameCodes(record.event.frame_set);
    record.event.frame_set.clear();
    record.event.text_embedding.clear();
    record.event.image_embedding.clear();
    row.event = std::move(record.event);
    return;
  }
  LtmEvent& e = record.event;
  Namespace& ns = EnsureNamespace(e.ns, static_cast<int>(e.text_embedding.size()),
                                  static_cast<int>(e.image_embedding.size()));
  // Validated when it was added; an index failure only costs this event's
  // retrieval until the next restart.
  (void)ns.text->Add(record.row, e.text_embedding);
  (void)ns.image->Add(record.row, e.image_embedding);
  ns.rows.insert(record.row);
  ns.graph_dirty = true;
  if (!ns.newest || e.timestamp > *ns.newest) ns.newest = e.timestamp;
  ids_[e.id] = record.row;
  Row r;
  r.base_importance = record.base_importance;
  r.frames = FrameCodes(e.frame_set);
  e.frame_set.clear();
  e.text_embedding.clear();
  e.image_embedding.clear();
  r.event = std::move(e);
  rows_[record.row] = std::move(r);
}

}  // namespace locomem::memory
