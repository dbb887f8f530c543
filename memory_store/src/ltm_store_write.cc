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
  return Enqueue(events, nullptr);
}

Result<std::vector<std::string>> LtmStore::Enqueue(const std::vector<LtmEvent>& events,
                                                   DecisionRecord* decision) {
  for (std::size_t i = 0; i < events.size(); ++i) LOCOMEM_RETURN_IF_ERROR(ValidateEvent(events[i], i));

  WriteRequest request;
  request.source = &events;
  request.decision = decision;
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
    // The record belongs to the event's namespace (the default one when it named none).
    if (decision != nullptr && !request.events.empty()) decision->ns = request.events.front().ns;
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

void LtmStore::WriteGroup(std::vector<WriteRequest*>& group) {
  std::vector<RecordWrite> writes(group.size());
  std::vector<RecordWrite*> pointers;
  for (std::size_t i = 0; i < group.size(); ++i) {
    WriteRequest& r = *group[i];
    RecordWrite& w = writes[i];
    if (r.access.empty()) {
      w.namespaces = &r.namespaces;
      w.events = &r.events;
      w.source = r.source;
      w.decision = r.decision;
    } else {
      w.access = &r.access;
    }
    pointers.push_back(&w);
  }
  {
    std::lock_guard db_lock(db_mu_);
    if (Status s = CheckOpenLocked(); !s.ok()) {
      for (WriteRequest* r : group) r->status = s;
      return;
    }
    (void)records_->WriteGroup(pointers);  // every write's status is set
  }
  for (std::size_t i = 0; i < group.size(); ++i) {
    group[i]->status = writes[i].status;
    group[i]->rows = std::move(writes[i].rows);
  }

  // Committed: mirror into memory (readers see the events from now on).
  std::unique_lock lock(state_mu_);
  for (WriteRequest* r : group) {
    if (r->status.ok() && r->access.empty()) MirrorLocked(*r);
  }
}

void LtmStore::MirrorLocked(WriteRequest& request) {
  // Index adds cannot fail on validated input except for allocation failures
  // inside hnswlib; the events are durable either way.
  Status index_status;
  for (std::size_t i = 0; i < request.events.size(); ++i) {
    const LtmEvent& e = request.events[i];
    const std::int64_t row = request.rows[i];
    if (rows_.count(row) != 0) continue;  // already applied by CatchUp (shared database)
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
