// Per-session ordered execution on a fixed worker pool.
//
// Events of one worker session must run one after another and in arrival
// order (the pipeline's STM and cycle counter depend on it), while events of
// different sessions run in parallel. Each session gets a "strand" (a FIFO of
// tasks); the strand, not the task, is what sits in the pool's ready queue,
// so at most one task of a session runs at any time.
//
// A caller that waits for its task anyway (a unary gRPC call, a REST
// request) may run it itself with RunHereOrSubmit: when nothing of its
// session is queued or running, nothing waits in the ready queue and fewer
// than `workers` tasks run, the task runs on the calling thread. That saves
// two thread hand-offs (to a worker and back) per event, and the bound on
// concurrently running tasks (`workers`, inline ones included) still holds.
//
// Locking: session strands live in `shard_count` independently locked
// shards (hash of the session id), so submitting for different sessions does
// not contend on one lock. The pool's ready queue lock (which also guards the
// count of running tasks) is held only briefly; the only nesting is a shard
// lock, then the ready queue lock (RunHereOrSubmit's slot check), never the
// reverse. No lock is held while a task runs.
//
// Thread safety: every method may be called from any thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "locomem/status.h"

namespace locomem::prediction {

class SessionExecutor {
 public:
  struct Options {
    int workers = 4;                 ///< threads running tasks (>= 1)
    std::size_t max_pending = 4096;  ///< queued + running tasks over all sessions
    int shard_count = 64;            ///< session map shards (>= 1)
  };

  explicit SessionExecutor(Options options);
  /// Equivalent to Shutdown().
  ~SessionExecutor();
  SessionExecutor(const SessionExecutor&) = delete;
  SessionExecutor& operator=(const SessionExecutor&) = delete;

  /// Queues `task` behind the earlier tasks of `session_id`. The task runs
  /// on a worker thread; it must not throw. RESOURCE_EXHAUSTED when
  /// `max_pending` tasks are already queued, UNAVAILABLE after Shutdown().
  Status Submit(const std::string& session_id, std::function<void()> task);

  /// Runs `task` on the calling thread if its session is idle, no strand
  /// waits in the ready queue and a run slot is free (the task has finished
  /// when this returns OK); otherwise queues it exactly like Submit. Tasks of
  /// the session submitted meanwhile run after it, in order. Same errors as
  /// Submit; the task must not throw either.
  Status RunHereOrSubmit(const std::string& session_id, std::function<void()> task);

  /// Refuses new tasks, runs every task already accepted, joins the workers.
  /// Idempotent.
  void Shutdown();

  /// Tasks of `session_id` queued and not yet started.
  [[nodiscard]] std::size_t QueuedFor(const std::string& session_id) const;
  /// Tasks accepted and not yet finished.
  [[nodiscard]] std::size_t pending() const { return pending_.load(); }
  [[nodiscard]] int workers() const { return static_cast<int>(threads_.size()); }

 private:
  struct Strand {
    std::string session_id;
    std::size_t shard = 0;
    std::deque<std::function<void()>> tasks;  // guarded by the shard's mutex
    bool scheduled = false;                   // in the ready queue or running
  };
  struct Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, std::shared_ptr<Strand>> strands;
  };

  Status Reserve();
  // Submit and RunHereOrSubmit: queue `task`, or run it here when allowed and possible.
  Status Schedule(const std::string& session_id, std::function<void()> task, bool may_run_here);
  std::shared_ptr<Strand>& StrandOf(Shard& shard, std::size_t shard_index, const std::string& session_id);
  // True (and one run slot taken) if a task may start now without passing
  // queued work; the caller holds its shard's lock.
  bool TryTakeRunSlot();
  void Post(std::shared_ptr<Strand> strand);
  void WorkerLoop();
  void RunOne(const std::shared_ptr<Strand>& strand);
  // After a strand's task finished: forget the strand if idle, else requeue
  // it; free the task's run slot and its pending count.
  void FinishTurn(const std::shared_ptr<Strand>& strand);

  Options options_;
  std::vector<std::unique_ptr<Shard>> shards_;
  std::atomic<std::size_t> pending_{0};
  std::atomic<bool> accepting_{true};

  std::mutex ready_mu_;
  std::condition_variable ready_cv_;
  std::condition_variable idle_cv_;
  std::deque<std::shared_ptr<Strand>> ready_;  // guarded by ready_mu_
  int running_ = 0;                            // tasks running now, inline ones too; guarded by ready_mu_
  bool stop_workers_ = false;                  // guarded by ready_mu_
  std::vector<std::thread> threads_;
  std::once_flag shutdown_once_;
};

}  // namespace locomem::prediction
