// Per-session ordered execution on a fixed worker pool, fair across tenants.
//
// Events of one worker session must run one after another and in arrival
// order (the pipeline's STM and cycle counter depend on it), while events of
// different sessions run in parallel. Each session gets a "strand" (a FIFO of
// tasks); the strand, not the task, is what sits in the pool's ready queue,
// so at most one task of a session runs at any time.
//
// Fairness: a strand belongs to the tenant (e.g. the principal) of the task
// that created it. Ready strands queue per tenant, and workers take tenants
// in turn (round robin), then strands of a tenant in order; a strand runs one
// task per turn. So one tenant with a thousand busy sessions gets one turn
// for each turn of a tenant with one session: its burst cannot starve others.
//
// Gates: a task may be queued closed (SubmitGated) to hold its session's
// place while other work (speech recognition) prepares it. A strand whose
// next task is closed is parked (not in the ready queue, taking no worker)
// until Gate::Open; the tasks behind it wait, in order.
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
    /// Scheduling priority of the worker threads (Linux nice, 0..19; 0 =
    /// the process's): a pool of long, deferrable work runs niced so that
    /// short work on other threads is not delayed by it.
    int thread_nice = 0;
  };
  /// Where a task queues: behind its session's earlier tasks, in its tenant's turn.
  struct Lane {
    std::string session_id;
    std::string tenant;  ///< "" is a tenant too (callers without identity)
  };
  class Gate;

  explicit SessionExecutor(Options options);
  /// Equivalent to Shutdown().
  ~SessionExecutor();
  SessionExecutor(const SessionExecutor&) = delete;
  SessionExecutor& operator=(const SessionExecutor&) = delete;

  /// Queues `task` behind the earlier tasks of its lane's session. The task
  /// runs on a worker thread; it must not throw. RESOURCE_EXHAUSTED
  /// (Overloaded) when `max_pending` tasks are already queued, UNAVAILABLE
  /// after Shutdown().
  Status Submit(const Lane& lane, std::function<void()> task);
  Status Submit(const std::string& session_id, std::function<void()> task) {
    return Submit(Lane{session_id, ""}, std::move(task));
  }

  /// Runs `task` on the calling thread if its session is idle, no strand
  /// waits in the ready queue and a run slot is free (the task has finished
  /// when this returns OK); otherwise queues it exactly like Submit. Tasks of
  /// the session submitted meanwhile run after it, in order. Same errors as
  /// Submit; the task must not throw either.
  Status RunHereOrSubmit(const Lane& lane, std::function<void()> task);
  Status RunHereOrSubmit(const std::string& session_id, std::function<void()> task) {
    return RunHereOrSubmit(Lane{session_id, ""}, std::move(task));
  }

  /// Queues `task` like Submit, closed: it (and every later task of its
  /// session) waits until the returned gate is opened. The gate must not
  /// outlive the executor; Shutdown() waits for it. Same errors as Submit.
  Result<std::unique_ptr<Gate>> SubmitGated(const Lane& lane, std::function<void()> task);

  /// Refuses new tasks, runs every task already accepted, joins the workers.
  /// Idempotent.
  void Shutdown();

  /// Tasks of `session_id` queued and not yet started.
  [[nodiscard]] std::size_t QueuedFor(const std::string& session_id) const;
  /// Tasks accepted and not yet finished.
  [[nodiscard]] std::size_t pending() const { return pending_.load(); }
  [[nodiscard]] int workers() const { return static_cast<int>(threads_.size()); }

 private:
  struct GateState {
    bool open = false;  // guarded by the strand's shard mutex
  };
  struct Task {
    std::function<void()> run;
    std::shared_ptr<GateState> gate;  // null: ready
  };
  struct Strand {
    std::string session_id;
    std::string tenant;
    std::size_t shard = 0;
    std::deque<Task> tasks;  // guarded by the shard's mutex
    bool scheduled = false;  // in the ready queue or running
    // The next task may run (the shard's lock held).
    [[nodiscard]] bool FrontReady() const {
      return !tasks.empty() && (!tasks.front().gate || tasks.front().gate->open);
    }
  };
  struct Shard {
    mutable std::mutex mu;
    std::unordered_map<std::string, std::shared_ptr<Strand>> strands;
  };

  Status Reserve();
  // Submit, RunHereOrSubmit and SubmitGated: queue `task` (closed behind
  // `gate` when set), or run it here when allowed and possible.
  Status Schedule(const Lane& lane, std::function<void()> task, bool may_run_here,
                  std::shared_ptr<GateState> gate = nullptr);
  std::shared_ptr<Strand>& StrandOf(Shard& shard, std::size_t shard_index, const Lane& lane);
  // Gate::Open: schedules the strand when the opened task is its next one.
  void OpenGate(const std::string& session_id, const std::shared_ptr<GateState>& gate);
  // True (and one run slot taken) if a task may start now without passing
  // queued work; the caller holds its shard's lock.
  bool TryTakeRunSlot();
  void Post(std::shared_ptr<Strand> strand);
  // The ready queue, fair across tenants (ready_mu_ held).
  void PushReadyLocked(std::shared_ptr<Strand> strand);
  std::shared_ptr<Strand> PopReadyLocked();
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
  // Ready strands per tenant, and the tenants with ready strands in turn order; guarded by ready_mu_.
  std::unordered_map<std::string, std::deque<std::shared_ptr<Strand>>> ready_by_tenant_;
  std::deque<std::string> tenant_turns_;
  std::size_t ready_count_ = 0;  // strands in ready_by_tenant_; guarded by ready_mu_
  int running_ = 0;              // tasks running now, inline ones too; guarded by ready_mu_
  bool stop_workers_ = false;    // guarded by ready_mu_
  std::vector<std::thread> threads_;
  std::once_flag shutdown_once_;
};

/// Opens a task queued with SubmitGated. Destroying an unopened gate opens
/// it, so a task is never held forever.
class SessionExecutor::Gate {
 public:
  ~Gate() { Open(); }
  Gate(const Gate&) = delete;
  Gate& operator=(const Gate&) = delete;
  /// Lets the task run in its session's turn. Idempotent.
  void Open() {
    if (executor_ == nullptr) return;
    executor_->OpenGate(session_id_, state_);
    executor_ = nullptr;
  }

 private:
  friend class SessionExecutor;
  Gate(SessionExecutor* executor, std::string session_id, std::shared_ptr<GateState> state)
      : executor_(executor), session_id_(std::move(session_id)), state_(std::move(state)) {}
  SessionExecutor* executor_;
  std::string session_id_;
  std::shared_ptr<GateState> state_;
};

}  // namespace locomem::prediction
