#include "locomem/prediction/session_executor.h"

#include <algorithm>

namespace locomem::prediction {

SessionExecutor::SessionExecutor(Options options) : options_(options) {
  options_.workers = std::max(1, options_.workers);
  options_.shard_count = std::max(1, options_.shard_count);
  options_.max_pending = std::max<std::size_t>(1, options_.max_pending);
  shards_.reserve(static_cast<std::size_t>(options_.shard_count));
  for (int i = 0; i < options_.shard_count; ++i) shards_.push_back(std::make_unique<Shard>());
  threads_.reserve(static_cast<std::size_t>(options_.workers));
  for (int i = 0; i < options_.workers; ++i) threads_.emplace_back([this] { WorkerLoop(); });
}

SessionExecutor::~SessionExecutor() {
  Shutdown();
}

Status SessionExecutor::Reserve() {
  // Count first, then check: Shutdown clears accepting_ and then waits for
  // pending_ to reach 0, so either it sees this reservation or this call
  // sees the shutdown (both are sequentially consistent atomics).
  const std::size_t before = pending_.fetch_add(1);
  Status refused;
  if (!accepting_.load()) {
    refused = Unavailable("the prediction service is shutting down");
  } else if (before >= options_.max_pending) {
    refused = ResourceExhausted("too many events queued (" + std::to_string(options_.max_pending) +
                                "); retry later");
  }
  if (refused.ok()) return refused;
  std::lock_guard lock(ready_mu_);
  if (pending_.fetch_sub(1) == 1) idle_cv_.notify_all();
  return refused;
}

std::shared_ptr<SessionExecutor::Strand>& SessionExecutor::StrandOf(Shard& shard, std::size_t shard_index,
                                                                    const std::string& session_id) {
  auto& strand = shard.strands[session_id];
  if (!strand) {
    strand = std::make_shared<Strand>();
    strand->session_id = session_id;
    strand->shard = shard_index;
  }
  return strand;
}

std::size_t SessionExecutor::QueuedFor(const std::string& session_id) const {
  const Shard& shard = *shards_[std::hash<std::string>{}(session_id) % shards_.size()];
  std::lock_guard lock(shard.mu);
  const auto it = shard.strands.find(session_id);
  return it == shard.strands.end() ? 0 : it->second->tasks.size();
}

Status SessionExecutor::Submit(const std::string& session_id, std::function<void()> task) {
  return Schedule(session_id, std::move(task), /*may_run_here=*/false);
}

Status SessionExecutor::RunHereOrSubmit(const std::string& session_id, std::function<void()> task) {
  return Schedule(session_id, std::move(task), /*may_run_here=*/true);
}

Status SessionExecutor::Schedule(const std::string& session_id, std::function<void()> task,
                                 bool may_run_here) {
  LOCOMEM_RETURN_IF_ERROR(Reserve());
  const std::size_t shard_index = std::hash<std::string>{}(session_id) % shards_.size();
  Shard& shard = *shards_[shard_index];
  std::shared_ptr<Strand> to_post, run_here;
  {
    std::lock_guard lock(shard.mu);
    auto& strand = StrandOf(shard, shard_index, session_id);
    if (may_run_here && !strand->scheduled && TryTakeRunSlot()) {
      // Scheduled without a queued task: later tasks of the session wait
      // in its strand until this one has finished.
      strand->scheduled = true;
      run_here = strand;
    } else {
      strand->tasks.push_back(std::move(task));
      if (!strand->scheduled) {
        strand->scheduled = true;
        to_post = strand;
      }
    }
  }
  if (to_post) Post(std::move(to_post));
  if (run_here) {
    task();
    FinishTurn(run_here);
  }
  return Status::Ok();
}

bool SessionExecutor::TryTakeRunSlot() {
  std::lock_guard lock(ready_mu_);
  if (stop_workers_ || !ready_.empty() || running_ >= options_.workers) return false;
  ++running_;
  return true;
}

void SessionExecutor::Post(std::shared_ptr<Strand> strand) {
  {
    std::lock_guard lock(ready_mu_);
    ready_.push_back(std::move(strand));
  }
  ready_cv_.notify_one();
}

void SessionExecutor::WorkerLoop() {
  for (;;) {
    std::shared_ptr<Strand> strand;
    {
      std::unique_lock lock(ready_mu_);
      ready_cv_.wait(lock, [&] {
        return (stop_workers_ && ready_.empty()) || (!ready_.empty() && running_ < options_.workers);
      });
      if (ready_.empty()) return;  // stop requested and nothing left
      strand = std::move(ready_.front());
      ready_.pop_front();
      ++running_;
    }
    RunOne(strand);
    FinishTurn(strand);
  }
}

void SessionExecutor::RunOne(const std::shared_ptr<Strand>& strand) {
  Shard& shard = *shards_[strand->shard];
  std::function<void()> task;
  {
    std::lock_guard lock(shard.mu);
    task = std::move(strand->tasks.front());
    strand->tasks.pop_front();
  }
  task();
}

void SessionExecutor::FinishTurn(const std::shared_ptr<Strand>& strand) {
  Shard& shard = *shards_[strand->shard];
  bool repost = false;
  {
    std::lock_guard lock(shard.mu);
    if (strand->tasks.empty()) {
      strand->scheduled = false;
      // Forget idle sessions so that the map does not grow with every session ever seen.
      auto it = shard.strands.find(strand->session_id);
      if (it != shard.strands.end() && it->second == strand) shard.strands.erase(it);
    } else {
      repost = true;  // one task per turn keeps busy sessions from starving others
    }
  }
  {
    // Requeue and free the run slot in one step: a caller of RunHereOrSubmit
    // must not see a free slot and an empty queue in between and pass ahead
    // of this session's waiting events. The pending count drops last, under
    // the same lock, so that Shutdown (waiting for 0) cannot return while
    // this thread still touches the executor.
    std::lock_guard lock(ready_mu_);
    if (repost) ready_.push_back(strand);
    --running_;
    ready_cv_.notify_one();  // a worker may have waited for the slot or the strand
    if (pending_.fetch_sub(1) == 1) idle_cv_.notify_all();
  }
}

void SessionExecutor::Shutdown() {
  std::call_once(shutdown_once_, [this] {
    accepting_.store(false);
    {
      std::unique_lock lock(ready_mu_);
      idle_cv_.wait(lock, [&] { return pending_.load() == 0; });
      stop_workers_ = true;
    }
    ready_cv_.notify_all();
    for (auto& t : threads_) t.join();
  });
}

}  // namespace locomem::prediction
