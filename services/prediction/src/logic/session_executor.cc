#include "locomem/prediction/session_executor.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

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
    refused = Overloaded("too many events queued (" + std::to_string(options_.max_pending) +
                         ", server.max_pending); retry later");
  }
  if (refused.ok()) return refused;
  std::lock_guard lock(ready_mu_);
  if (pending_.fetch_sub(1) == 1) idle_cv_.notify_all();
  return refused;
}

std::shared_ptr<SessionExecutor::Strand>& SessionExecutor::StrandOf(Shard& shard, std::size_t shard_index,
                                                                    const Lane& lane) {
  auto& strand = shard.strands[lane.session_id];
  if (!strand) {
    strand = std::make_shared<Strand>();
    strand->session_id = lane.session_id;
    strand->tenant = lane.tenant;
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

Status SessionExecutor::Submit(const Lane& lane, std::function<void()> task) {
  return Schedule(lane, std::move(task), /*may_run_here=*/false);
}

Status SessionExecutor::RunHereOrSubmit(const Lane& lane, std::function<void()> task) {
  return Schedule(lane, std::move(task), /*may_run_here=*/true);
}

Result<std::unique_ptr<SessionExecutor::Gate>> SessionExecutor::SubmitGated(const Lane& lane,
                                                                            std::function<void()> task) {
  auto state = std::make_shared<GateState>();
  LOCOMEM_RETURN_IF_ERROR(Schedule(lane, std::move(task), /*may_run_here=*/false, state));
  return std::unique_ptr<Gate>(new Gate(this, lane.session_id, std::move(state)));
}

Status SessionExecutor::Schedule(const Lane& lane, std::function<void()> task, bool may_run_here,
                                 std::shared_ptr<GateState> gate) {
  LOCOMEM_RETURN_IF_ERROR(Reserve());
  const std::size_t shard_index = std::hash<std::string>{}(lane.session_id) % shards_.size();
  Shard& shard = *shards_[shard_index];
  std::shared_ptr<Strand> to_post, run_here;
  {
    std::lock_guard lock(shard.mu);
    auto& strand = StrandOf(shard, shard_index, lane);
    // A parked strand (closed next task) is not scheduled but not idle either.
    if (may_run_here && !strand->scheduled && strand->tasks.empty() && TryTakeRunSlot()) {
      // Scheduled without a queued task: later tasks of the session wait
      // in its strand until this one has finished.
      strand->scheduled = true;
      run_here = strand;
    } else {
      strand->tasks.push_back(Task{std::move(task), std::move(gate)});
      if (!strand->scheduled && strand->FrontReady()) {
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

void SessionExecutor::OpenGate(const std::string& session_id, const std::shared_ptr<GateState>& gate) {
  const std::size_t shard_index = std::hash<std::string>{}(session_id) % shards_.size();
  Shard& shard = *shards_[shard_index];
  std::shared_ptr<Strand> to_post;
  {
    std::lock_guard lock(shard.mu);
    gate->open = true;
    // The strand lives while it has tasks, so a gated task keeps it in the map.
    const auto it = shard.strands.find(session_id);
    if (it == shard.strands.end()) return;
    const auto& strand = it->second;
    if (!strand->scheduled && strand->FrontReady() && strand->tasks.front().gate == gate) {
      strand->scheduled = true;
      to_post = strand;
    }
  }
  if (to_post) Post(std::move(to_post));
}

bool SessionExecutor::TryTakeRunSlot() {
  std::lock_guard lock(ready_mu_);
  if (stop_workers_ || ready_count_ > 0 || running_ >= options_.workers) return false;
  ++running_;
  return true;
}

void SessionExecutor::PushReadyLocked(std::shared_ptr<Strand> strand) {
  auto& line = ready_by_tenant_[strand->tenant];
  if (line.empty()) tenant_turns_.push_back(strand->tenant);
  line.push_back(std::move(strand));
  ++ready_count_;
}

std::shared_ptr<SessionExecutor::Strand> SessionExecutor::PopReadyLocked() {
  const std::string tenant = std::move(tenant_turns_.front());
  tenant_turns_.pop_front();
  const auto it = ready_by_tenant_.find(tenant);
  std::shared_ptr<Strand> strand = std::move(it->second.front());
  it->second.pop_front();
  // The tenant's next strand waits for the tenant's next turn.
  if (it->second.empty()) {
    ready_by_tenant_.erase(it);
  } else {
    tenant_turns_.push_back(tenant);
  }
  --ready_count_;
  return strand;
}

void SessionExecutor::Post(std::shared_ptr<Strand> strand) {
  {
    std::lock_guard lock(ready_mu_);
    PushReadyLocked(std::move(strand));
  }
  ready_cv_.notify_one();
}

void SessionExecutor::WorkerLoop() {
  if (options_.thread_nice > 0) {
    // Per thread on Linux: the thread id is a PRIO_PROCESS target of its own.
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), options_.thread_nice);
  }
  for (;;) {
    std::shared_ptr<Strand> strand;
    {
      std::unique_lock lock(ready_mu_);
      ready_cv_.wait(lock, [&] {
        return (stop_workers_ && ready_count_ == 0) || (ready_count_ > 0 && running_ < options_.workers);
      });
      if (ready_count_ == 0) return;  // stop requested and nothing left
      strand = PopReadyLocked();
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
    task = std::move(strand->tasks.front().run);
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
    } else if (!strand->FrontReady()) {
      strand->scheduled = false;  // parked until its gate opens (OpenGate posts it)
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
    if (repost) PushReadyLocked(strand);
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
