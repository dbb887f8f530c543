// LtmStore: adding events (and persisting reinforcement) with group commit.
//
// A call validates its events, reserves their ids and namespaces (so that
// concurrent calls cannot collide), queues itself and waits. Whichever
// waiting thread finds no commit in flight becomes the leader: it takes the
// whole queue, writes it in one transaction (a savepoint per call, so calls
// fail independently), commits (one fsync), mirrors the committed events into
// memory, wakes everyone and steps down. Calls that queued meanwhile form the
// next group. No thread waits for a timer: a lone writer commits at once.
#include <cstdio>
#include <string_view>

#include "locomem/memory/ltm_store.h"
#include "ltm_write_request.h"
#include "sqlite_db.h"

namespace locomem::memory {

std::string LtmStore::NewIdLocked() {
  while (true) {
    char buf[24];
    std::snprintf(buf, sizeof(buf), "ev-%016llx", static_cast<unsigned long long>(id_rng_()));
    if (ids_.count(buf) == 0 && pending_ids_.count(buf) == 0) return buf;
  }
}

Result<std::string> LtmStore::Add(const LtmEvent& event) {
  const std::vector<LtmEvent> one{event};
  LOCOMEM_ASSIGN_OR_RETURN(auto ids, AddBatch(one));
  return ids.front();
}

Result<std::vector<std::string>> LtmStore::AddBatch(const std::vector<LtmEvent>& events) {
  if (events.empty()) return InvalidArgument("no events to add");
  for (std::size_t i = 0; i < events.size(); ++i) LOCOMEM_RETURN_IF_ERROR(ValidateEvent(events[i], i));

  WriteRequest request;
  request.source = &events;
  request.events.reserve(events.size());
  {
    std::shared_lock state(state_mu_);
    LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
    std::lock_guard commit(commit_mu_);
    // Resolve ids, namespaces and dimensions against the committed state and
    // everything still queued, before anything is written.
    std::unordered_set<std::string> batch_ids;
    for (std::size_t i = 0; i < events.size(); ++i) {
      const LtmEvent& in = events[i];
      LtmEvent e;
      e.id = in.id;
      e.ns = in.ns.empty() ? std::string(kDefaultNamespace) : in.ns;
      e.session_id = in.session_id;
      e.mode = in.mode;
      e.confirmed_mode = in.confirmed_mode;
      e.scores = in.scores;
      e.command = in.command;
      e.summary = in.summary;
      e.timestamp = in.timestamp;
      e.label_source = in.label_source;
      const int tdim = static_cast<int>(in.text_embedding.size());
      const int idim = static_cast<int>(in.image_embedding.size());
      std::pair<int, int> dims{tdim, idim};
      if (auto it = namespaces_.find(e.ns); it != namespaces_.end()) {
        dims = {it->second.text_dim, it->second.image_dim};
      } else if (auto pit = pending_namespaces_.find(e.ns); pit != pending_namespaces_.end()) {
        dims = pit->second.first;
        request.namespaces.emplace(e.ns, dims);
      } else if (auto rit = request.namespaces.find(e.ns); rit != request.namespaces.end()) {
        dims = rit->second;
      } else {
        request.namespaces.emplace(e.ns, dims);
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
      } else if (ids_.count(e.id) != 0 || pending_ids_.count(e.id) != 0 || batch_ids.count(e.id) != 0) {
        return Status(StatusCode::kAlreadyExists,
                      "event " + std::to_string(i) + ": id '" + e.id + "' already exists");
      }
      batch_ids.insert(e.id);
      e.category = CategoryOf(e.effective_mode());
      e.importance = e.scores.importance;
      e.last_reinforced = e.timestamp;
      e.access_count = 0;
      request.events.push_back(std::move(e));
    }
    pending_ids_.insert(batch_ids.begin(), batch_ids.end());
    for (const auto& [name, dims] : request.namespaces) {
      auto& slot = pending_namespaces_[name];
      slot.first = dims;
      ++slot.second;
    }
    commit_queue_.push_back(&request);
  }
  AwaitCommit(request);
  if (!request.status.ok()) return request.status;
  std::vector<std::string> ids;
  ids.reserve(request.events.size());
  for (const auto& e : request.events) ids.push_back(e.id);
  return ids;
}

void LtmStore::AwaitCommit(WriteRequest& request) {
  std::unique_lock commit(commit_mu_);
  while (!request.done) {
    if (commit_leader_) {
      commit_cv_.wait(commit);
      continue;
    }
    commit_leader_ = true;
    std::vector<WriteRequest*> group(commit_queue_.begin(), commit_queue_.end());
    commit_queue_.clear();
    commit.unlock();
    WriteGroup(group);
    commit.lock();
    for (WriteRequest* r : group) {
      ReleasePendingLocked(*r);
      r->done = true;
    }
    commit_leader_ = false;
    commit_cv_.notify_all();
  }
}

void LtmStore::ReleasePendingLocked(const WriteRequest& request) {
  for (const auto& e : request.events) pending_ids_.erase(e.id);
  for (const auto& [name, dims] : request.namespaces) {
    auto it = pending_namespaces_.find(name);
    if (it != pending_namespaces_.end() && --it->second.second == 0) pending_namespaces_.erase(it);
  }
}

namespace {

Status WriteAccess(sqlite::Statement& upd, const std::vector<AccessWrite>& access) {
  for (const auto& u : access) {
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(1, u.access_count));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(2, u.base));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(3, u.last_reinforced));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(4, u.importance));
    LOCOMEM_RETURN_IF_ERROR(upd.Bind(5, u.row));
    LOCOMEM_RETURN_IF_ERROR(upd.Run());
  }
  return Status::Ok();
}

Status InsertRequestRows(sqlite::Database& db, sqlite::Statement& ns_ins, sqlite::Statement& ins,
                         const std::map<std::string, std::pair<int, int>>& namespaces,
                         const std::vector<LtmEvent>& events, const std::vector<LtmEvent>& source,
                         std::vector<std::int64_t>* rows) {
  for (const auto& [name, dims] : namespaces) {
    LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(1, std::string_view(name)));
    LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(2, static_cast<std::int64_t>(dims.first)));
    LOCOMEM_RETURN_IF_ERROR(ns_ins.Bind(3, static_cast<std::int64_t>(dims.second)));
    LOCOMEM_RETURN_IF_ERROR(ns_ins.Run());
  }
  for (std::size_t i = 0; i < events.size(); ++i) {
    const LtmEvent& e = events[i];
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
    LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(17, source[i].text_embedding));
    LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(18, source[i].image_embedding));
    LOCOMEM_RETURN_IF_ERROR(ins.Bind(19, static_cast<std::int64_t>(e.label_source)));
    LOCOMEM_RETURN_IF_ERROR(ins.BindBlob(20, source[i].frame_set));
    LOCOMEM_RETURN_IF_ERROR(ins.Run());
    rows->push_back(db.LastInsertRowId());
  }
  return Status::Ok();
}

}  // namespace

void LtmStore::WriteGroup(std::vector<WriteRequest*>& group) {
  auto fail_all = [&](const Status& s) {
    for (WriteRequest* r : group) {
      if (r->status.ok()) r->status = s;
    }
  };
  {
    std::lock_guard db_lock(db_mu_);
    if (Status s = CheckOpenLocked(); !s.ok()) return fail_all(s);
    sqlite::Transaction txn(*db_);
    if (Status s = txn.Begin(); !s.ok()) return fail_all(s);
    // A namespace queued by two calls of one group is inserted by whichever
    // runs first; OR IGNORE lets the other (or a later group) pass. The
    // statements are the connection's cached ones: every group runs them.
    auto ns_ins = db_->Cached("INSERT OR IGNORE INTO namespaces(name, text_dim, image_dim) VALUES (?, ?, ?)");
    auto ins = db_->Cached(
        "INSERT INTO events(id, namespace, session_id, mode, confirmed_mode, category, "
        "confidence, vagueness, discrepancy, importance_score, command, summary, timestamp, "
        "base_importance, last_reinforced, importance, access_count, text_embedding, "
        "image_embedding, label_source, frame_set) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,0,?,?,?,?)");
    auto upd = db_->Cached(
        "UPDATE events SET access_count = ?, base_importance = ?, last_reinforced = ?, importance = ? "
        "WHERE row = ?");
    if (!ns_ins.ok()) return fail_all(ns_ins.status());
    if (!ins.ok()) return fail_all(ins.status());
    if (!upd.ok()) return fail_all(upd.status());
    sqlite::Statement& ns_stmt = **ns_ins;
    sqlite::Statement& ins_stmt = **ins;
    sqlite::Statement& upd_stmt = **upd;
    bool any = false;
    for (WriteRequest* r : group) {
      if (Status s = db_->ExecCached("SAVEPOINT add_call"); !s.ok()) return fail_all(s);
      Status s = r->access.empty() ? InsertRequestRows(*db_, ns_stmt, ins_stmt, r->namespaces, r->events,
                                                       *r->source, &r->rows)
                                   : WriteAccess(upd_stmt, r->access);
      if (!s.ok()) {
        // Undo just this call; the statements may be mid-step.
        ns_stmt.Reset();
        ins_stmt.Reset();
        upd_stmt.Reset();
        if (Status u = db_->Exec("ROLLBACK TO add_call"); !u.ok()) return fail_all(u);
        r->status = s;
        r->rows.clear();
      } else {
        any = true;
      }
      if (Status rs = db_->ExecCached("RELEASE add_call"); !rs.ok()) return fail_all(rs);
    }
    if (!any) return;  // the transaction rolls back (nothing to keep)
    if (Status s = txn.Commit(); !s.ok()) return fail_all(s);
  }

  // Committed: mirror into memory (readers see the events from now on).
  std::unique_lock lock(state_mu_);
  for (WriteRequest* r : group) {
    if (r->status.ok()) MirrorLocked(*r);
  }
}

void LtmStore::MirrorLocked(WriteRequest& request) {
  // Index adds cannot fail on validated input except for allocation failures
  // inside hnswlib; the events are durable either way.
  Status index_status;
  for (std::size_t i = 0; i < request.events.size(); ++i) {
    const LtmEvent& e = request.events[i];
    const std::int64_t row = request.rows[i];
    const auto nsit = request.namespaces.find(e.ns);
    const auto dims = nsit != request.namespaces.end() ? nsit->second : std::pair<int, int>{0, 0};
    Namespace& ns = EnsureNamespace(e.ns, dims.first, dims.second);
    const LtmEvent& src = (*request.source)[i];
    if (Status s = ns.text->Add(row, src.text_embedding); !s.ok() && index_status.ok()) index_status = s;
    if (Status s = ns.image->Add(row, src.image_embedding); !s.ok() && index_status.ok()) index_status = s;
    ns.rows.insert(row);
    ns.graph_dirty = true;
    if (!ns.newest || e.timestamp > *ns.newest) ns.newest = e.timestamp;
    ids_[e.id] = row;
    Row r;
    r.base_importance = e.importance;
    r.event = e;
    r.frames = FrameCodes(src.frame_set);
    rows_[row] = std::move(r);
  }
  if (!index_status.ok()) {
    request.status =
        Internal("events were stored but not all could be indexed (they will be after a restart): " +
                 index_status.message());
  }
}

}  // namespace locomem::memory
