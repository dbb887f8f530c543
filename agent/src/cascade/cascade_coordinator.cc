// The cascade coordinator (see cascade_coordinator.h for the contract).
//
// Per event a Slot holds the provisional answer, the inputs of the local run
// (for the LLM's replay) and, under its session's lock, the LLM outcome and
// the commit/delivery state. Invariants (session lock held):
//  - at most one slot per session is uncommitted, and it is the newest;
//  - a resolved slot is committed (the resolver commits when nobody did);
//  - revisions are delivered from the front of `undelivered` only, and only
//    after the slot's provisional answer was handed out, which keeps the
//    per-session order provisional(N) < revision(N) < revision(N+1).
#include "locomem/agent/cascade/cascade_coordinator.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "cascade/load_control.h"
#include "cascade/revision_note.h"

namespace locomem::agent::cascade {
namespace {

using Clock = std::chrono::steady_clock;

/// Memory writes of a commit get this long; a slower memory degrades the
/// record (logged) rather than holding the session's next event.
constexpr std::chrono::milliseconds kCommitTimeout{2000};

double MsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct SessionState;

struct Slot {
  Event event;                                  // what the LLM re-predicts
  RequestOptions opts;                          // the caller's overrides (no deadline, no deferral)
  PredictionResult provisional;                 // with `deferred` until committed
  std::shared_ptr<const DeferredStore> inputs;  // the local run's inputs, for replay
  std::string ask_reason;
  bool safety = false;
  Clock::time_point provisional_at;
  Clock::time_point llm_deadline;
  CascadeListener listener;
  std::shared_ptr<SessionState> session;
  // Guarded by session->mu.
  bool provisional_sent = false;
  bool resolved = false;
  bool committed = false;
  bool remembered = false;
  std::optional<PredictionResult> revision;
  std::optional<SkipReason> skip;
  std::string error;
  Clock::time_point resolved_at;
};

struct JobRef {
  std::shared_ptr<Slot> slot;
  [[nodiscard]] bool safety_critical() const { return slot->safety; }
};

struct SessionState {
  std::mutex mu;
  std::condition_variable cv;
  std::shared_ptr<Slot> uncommitted;
  std::deque<std::shared_ptr<Slot>> undelivered;
  bool delivering = false;
};

}  // namespace

std::string_view SkipReasonName(SkipReason r) {
  switch (r) {
    case SkipReason::kPolicy:
      return "policy";
    case SkipReason::kNoLlm:
      return "no_llm";
    case SkipReason::kQueueFull:
      return "queue_full";
    case SkipReason::kBudget:
      return "budget";
    case SkipReason::kDeadline:
      return "deadline";
    case SkipReason::kCircuitOpen:
      return "circuit_open";
    case SkipReason::kLlmError:
      return "llm_error";
    case SkipReason::kShutdown:
      return "shutdown";
  }
  return "llm_error";
}

struct CascadeCoordinator::Impl {
  CascadeConfig cfg;
  std::shared_ptr<Pipeline> pipeline;
  std::shared_ptr<PerceptionBackend> llm;
  CascadeObserver* observer = nullptr;
  SheddingQueue<JobRef> queue;
  TokenLedger ledger;
  CircuitBreaker breaker;

  mutable std::mutex sessions_mu;
  std::unordered_map<std::string, std::shared_ptr<SessionState>> sessions;

  mutable std::mutex stats_mu;
  CascadeStats stats;

  std::mutex idle_mu;
  std::condition_variable idle_cv;
  std::atomic<int> outstanding{0};  // scheduled slots whose revision is not delivered yet
  std::atomic<int> running{0};
  std::atomic<bool> accepting{true};
  std::vector<std::thread> workers;
  std::once_flag shutdown_once;

  Impl(CascadeConfig c, std::shared_ptr<Pipeline> p, std::shared_ptr<PerceptionBackend> l, CascadeObserver* o)
      : cfg(std::move(c)),
        pipeline(std::move(p)),
        llm(std::move(l)),
        observer(o),
        queue(static_cast<std::size_t>(std::max(0, cfg.max_queue))),
        ledger(cfg.daily_token_budget),
        breaker(cfg.circuit_failures, cfg.circuit_open_for) {}

  std::shared_ptr<SessionState> Session(const std::string& id) {
    std::lock_guard lock(sessions_mu);
    auto& s = sessions[id];
    if (!s) s = std::make_shared<SessionState>();
    return s;
  }

  void CountSkip(SkipReason r) {
    {
      std::lock_guard lock(stats_mu);
      ++stats.skips[static_cast<std::size_t>(r)];
    }
    if (observer) observer->OnSkip(r);
  }

  void ReportQueue() {
    if (observer) observer->OnQueue(static_cast<int>(queue.size()), running.load());
  }

  /// Writes the slot's record (session->mu held).
  void Commit(Slot& slot, bool use_revision) {
    PredictionResult& rec = use_revision ? *slot.revision : slot.provisional;
    RequestOptions o;
    o.deadline = Clock::now() + kCommitTimeout;
    // The record's outcome is the answer given first; a remembered revision is its revision.
    o.decisions = slot.opts.decisions;
    o.decision_context = slot.opts.decision_context;
    if (use_revision) o.decision_answered = &slot.provisional;
    const Status s = pipeline->Commit(rec, o);
    if (!s.ok()) {
      {
        std::lock_guard lock(stats_mu);
        ++stats.commit_errors;
      }
      spdlog::warn("cascade: memory write of event {} (session {}) failed: {}", slot.provisional.event_id,
                   slot.provisional.session_id, s.ToString());
    }
    slot.committed = true;
    slot.remembered = use_revision;
    if (slot.session->uncommitted.get() == &slot) slot.session->uncommitted.reset();
    slot.session->cv.notify_all();
  }

  /// The session's pending event is committed before its next one runs.
  void CommitPending(SessionState& s, bool may_wait) {
    std::unique_lock lock(s.mu);
    const std::shared_ptr<Slot> slot = s.uncommitted;
    if (!slot) return;
    if (may_wait && cfg.commit == CommitPolicy::kMaxRevisionAge) {
      s.cv.wait_until(lock, slot->provisional_at + cfg.max_revision_age, [&] { return slot->committed; });
    }
    if (!slot->committed) Commit(*slot, false);
  }

  /// The LLM outcome of a slot: its revision, or why there is none.
  void Resolve(const std::shared_ptr<Slot>& slot, std::optional<PredictionResult> revision,
               std::optional<SkipReason> skip, std::string error = {}) {
    SessionState& s = *slot->session;
    {
      std::lock_guard lock(s.mu);
      slot->resolved = true;
      slot->resolved_at = Clock::now();
      slot->revision = std::move(revision);
      slot->skip = skip;
      slot->error = std::move(error);
      if (!slot->committed) {
        const bool in_time =
            slot->revision.has_value() && (cfg.commit == CommitPolicy::kBeforeNextEvent ||
                                           slot->resolved_at <= slot->provisional_at + cfg.max_revision_age);
        Commit(*slot, in_time);
      }
    }
    if (skip) CountSkip(*skip);
    Deliver(s);
  }

  Revision Build(const Slot& slot) const {
    Revision r;
    r.event_id = slot.provisional.event_id;
    r.session_id = slot.provisional.session_id;
    r.from_llm = slot.revision.has_value();
    r.result = r.from_llm ? *slot.revision : slot.provisional;
    r.result.deferred.reset();
    r.skip = slot.skip;
    r.error = slot.error;
    r.provisional_mode = slot.provisional.final.mode;
    if (r.from_llm) {
      r.mode_changed = r.result.final.mode != r.provisional_mode;
      r.agreed = r.result.guard.original_mode == slot.provisional.guard.original_mode;
      r.tokens = r.result.llm_tokens;
    }
    r.remembered = slot.remembered;
    r.latency_ms = MsBetween(slot.provisional_at, slot.resolved_at);
    r.note = RevisionNote(r, slot.provisional, slot.ask_reason, cfg.commit);
    return r;
  }

  /// Hands out the resolved revisions at the front of the session's queue,
  /// one thread at a time, without holding the lock during callbacks.
  void Deliver(SessionState& s) {
    std::unique_lock lock(s.mu);
    if (s.delivering) return;
    s.delivering = true;
    while (!s.undelivered.empty() && s.undelivered.front()->resolved &&
           s.undelivered.front()->provisional_sent) {
      const std::shared_ptr<Slot> slot = s.undelivered.front();
      s.undelivered.pop_front();
      const Revision r = Build(*slot);
      lock.unlock();
      {
        std::lock_guard sl(stats_mu);
        if (r.from_llm) {
          ++stats.revisions;
          if (r.agreed) ++stats.agreements;
          if (r.mode_changed) ++stats.mode_changes;
          if (r.remembered)
            ++stats.remembered;
          else
            ++stats.late;
        }
      }
      if (slot->listener.on_revision) slot->listener.on_revision(r);
      if (observer) observer->OnRevision(r);
      {
        std::lock_guard il(idle_mu);
        --outstanding;
      }
      idle_cv.notify_all();
      lock.lock();
    }
    s.delivering = false;
  }

  void RunJob(const std::shared_ptr<Slot>& slot) {
    if (Clock::now() >= slot->llm_deadline)
      return Resolve(slot, std::nullopt, SkipReason::kDeadline,
                     "the LLM job waited past its deadline in the queue");
    if (ledger.Exhausted())
      return Resolve(slot, std::nullopt, SkipReason::kBudget, "the daily token budget is spent");
    if (!breaker.Acquire().allowed)
      return Resolve(slot, std::nullopt, SkipReason::kCircuitOpen, "LLM calls are paused");
    RequestOptions o = slot->opts;
    o.defer_store = true;
    o.backend = llm;
    o.reinforce_ltm = false;  // the local run already counted this retrieval
    o.replay = slot->inputs.get();
    o.deadline = slot->llm_deadline;
    {
      std::lock_guard lock(stats_mu);
      ++stats.llm_calls;
    }
    auto r = pipeline->Predict(slot->event, o);
    if (!r.ok()) {
      breaker.Failure();
      const SkipReason why =
          r.status().code() == StatusCode::kDeadlineExceeded ? SkipReason::kDeadline : SkipReason::kLlmError;
      return Resolve(slot, std::nullopt, why, r.status().ToString());
    }
    breaker.Success();
    ledger.Add(slot->provisional.session_id, r->llm_tokens);
    if (observer && r->llm_tokens > 0) observer->OnTokens(r->llm_tokens);
    Resolve(slot, std::move(r).value(), std::nullopt);
  }

  void WorkerLoop() {
    while (auto job = queue.Pop()) {
      ++running;
      ReportQueue();
      RunJob(job->slot);
      {
        std::lock_guard il(idle_mu);
        --running;
      }
      idle_cv.notify_all();
      ReportQueue();
    }
  }

  std::optional<SkipReason> Decide(const PredictionResult& r, bool safety) const {
    if (!llm) return SkipReason::kNoLlm;
    switch (cfg.policy) {
      case LlmPolicy::kAlways:
        break;
      case LlmPolicy::kWhenUnclear:
        if (r.clarity > r.threshold) return SkipReason::kPolicy;
        break;
      case LlmPolicy::kSafetyModesOnly:
        if (!safety) return SkipReason::kPolicy;
        break;
    }
    if (!breaker.WouldAllow()) return SkipReason::kCircuitOpen;
    if (ledger.Exhausted()) return SkipReason::kBudget;
    return std::nullopt;
  }
};

CascadeCoordinator::CascadeCoordinator(CascadeConfig cfg, std::shared_ptr<Pipeline> pipeline,
                                       std::shared_ptr<PerceptionBackend> llm, CascadeObserver* observer)
    : impl_(std::make_unique<Impl>(std::move(cfg), std::move(pipeline), std::move(llm), observer)) {
  const int n = std::max(1, impl_->cfg.max_concurrent_llm);
  for (int i = 0; i < n; ++i) impl_->workers.emplace_back([this] { impl_->WorkerLoop(); });
}

CascadeCoordinator::~CascadeCoordinator() {
  Shutdown();
}

const CascadeConfig& CascadeCoordinator::config() const {
  return impl_->cfg;
}
Pipeline& CascadeCoordinator::pipeline() {
  return *impl_->pipeline;
}

Result<ProvisionalAnswer> CascadeCoordinator::Predict(Event event, const RequestOptions& opts,
                                                      CascadeListener listener) {
  Impl& im = *impl_;
  if (!im.accepting) return Unavailable("the cascade is shutting down");
  const auto start = Clock::now();
  const std::shared_ptr<SessionState> session = im.Session(event.session_id);
  im.CommitPending(*session, true);

  RequestOptions local = opts;
  local.defer_store = true;
  local.backend = nullptr;
  local.replay = nullptr;
  // The local run's memory calls get the local budget from now: a wait for
  // the previous event's revision (kMaxRevisionAge) must not starve them. The
  // reported latency still counts from `start`.
  const auto run_start = Clock::now();
  const auto local_deadline = start + im.cfg.local_deadline;
  const auto memory_deadline = run_start + im.cfg.local_deadline;
  local.deadline = opts.deadline ? std::min(*opts.deadline, memory_deadline) : memory_deadline;
  if (opts.deadline && *opts.deadline <= run_start) local.deadline = opts.deadline;
  Event llm_event = event;  // frames share their pixel buffers
  auto r = im.pipeline->Predict(std::move(event), local);
  if (!r.ok()) return r.status();

  auto slot = std::make_shared<Slot>();
  slot->provisional = std::move(r).value();
  slot->provisional_at = Clock::now();
  slot->inputs = std::make_shared<const DeferredStore>(*slot->provisional.deferred);
  llm_event.event_id = slot->provisional.event_id;
  slot->event = std::move(llm_event);
  slot->opts = opts;
  slot->opts.deadline.reset();
  slot->listener = std::move(listener);
  slot->session = session;
  const PredictionResult& p = slot->provisional;
  slot->safety = IsSafetyCritical(p.initial.mode) || IsSafetyCritical(p.final.mode) || p.guard.overridden ||
                 IsSafetyCritical(p.guard.original_mode);
  slot->llm_deadline = slot->provisional_at + im.cfg.llm_deadline;
  slot->ask_reason = AskReason(im.cfg.policy, p);

  ProvisionalAnswer ans;
  ans.result = p;
  ans.result.deferred.reset();
  ans.safety_critical = slot->safety;
  ans.latency_ms = MsBetween(start, slot->provisional_at);
  ans.within_deadline = slot->provisional_at <= local_deadline;
  ans.skip = im.Decide(p, slot->safety);

  std::optional<JobRef> evicted;
  if (!ans.skip) {
    {
      std::lock_guard lock(session->mu);
      session->uncommitted = slot;
      session->undelivered.push_back(slot);
    }
    {
      std::lock_guard il(im.idle_mu);
      ++im.outstanding;
    }
    auto adm = im.queue.Push(JobRef{slot});
    evicted = std::move(adm.evicted);
    if (!adm.admitted) {
      ans.skip = im.accepting ? SkipReason::kQueueFull : SkipReason::kShutdown;
      std::lock_guard lock(session->mu);
      session->undelivered.pop_back();  // nobody else appends to this session meanwhile
      {
        std::lock_guard il(im.idle_mu);
        --im.outstanding;
      }
    }
  }
  if (ans.skip) {
    std::lock_guard lock(session->mu);
    im.Commit(*slot, false);
  }
  ans.revision_pending = !ans.skip.has_value();
  {
    std::lock_guard lock(im.stats_mu);
    ++im.stats.events;
    if (!ans.within_deadline) ++im.stats.provisional_over_deadline;
    if (ans.revision_pending) ++im.stats.llm_scheduled;
  }
  if (ans.skip) im.CountSkip(*ans.skip);
  if (slot->listener.on_provisional) slot->listener.on_provisional(ans);
  if (im.observer) im.observer->OnProvisional(ans);
  if (ans.revision_pending) {
    {
      std::lock_guard lock(session->mu);
      slot->provisional_sent = true;
    }
    im.Deliver(*session);
  }
  if (evicted) {
    im.Resolve(evicted->slot, std::nullopt, SkipReason::kQueueFull,
               "shed from the LLM queue to admit a safety-critical event");
  }
  im.idle_cv.notify_all();
  im.ReportQueue();
  return ans;
}

Result<UnaryAnswer> CascadeCoordinator::PredictUnary(Event event, const RequestOptions& opts,
                                                     bool wait_for_llm) {
  struct Waiter {
    std::mutex mu;
    std::condition_variable cv;
    std::optional<Revision> revision;
  };
  auto w = std::make_shared<Waiter>();
  CascadeListener l;
  l.on_revision = [w](const Revision& r) {
    {
      std::lock_guard lock(w->mu);
      w->revision = r;
    }
    w->cv.notify_all();
  };
  LOCOMEM_ASSIGN_OR_RETURN(ProvisionalAnswer ans, Predict(std::move(event), opts, std::move(l)));
  UnaryAnswer u;
  u.result = std::move(ans.result);
  u.provisional_latency_ms = ans.latency_ms;
  u.revision_pending = ans.revision_pending;
  u.provisional_mode = u.result.final.mode;
  u.skip = ans.skip;
  if (!ans.revision_pending) {
    u.revision_note =
        "no LLM revision (" + std::string(SkipReasonName(*ans.skip)) + "); the local answer is final";
    return u;
  }
  if (!wait_for_llm) {
    u.revision_note = "local answer; the LLM revision runs behind it";
    return u;
  }
  const auto deadline = opts.deadline.value_or(Clock::now() + impl_->cfg.llm_deadline);
  std::unique_lock lock(w->mu);
  w->cv.wait_until(lock, deadline, [&] { return w->revision.has_value(); });
  if (!w->revision) {
    u.revision_note = "the LLM revision did not arrive before the caller's deadline; the local answer stands";
    if (u.result.fallback_reason.empty()) u.result.fallback_reason = "cascade: " + u.revision_note;
    return u;
  }
  u.revision_pending = false;
  u.revision_note = w->revision->note;
  u.skip = w->revision->skip;
  u.delivered = w->revision;
  if (w->revision->from_llm) {
    u.result = std::move(w->revision->result);
    u.revision = 1;
  }
  return u;
}

void CascadeCoordinator::EndSession(const std::string& session_id) {
  Impl& im = *impl_;
  std::shared_ptr<SessionState> s;
  {
    std::lock_guard lock(im.sessions_mu);
    const auto it = im.sessions.find(session_id);
    if (it != im.sessions.end()) {
      s = it->second;
      im.sessions.erase(it);
    }
  }
  if (s) im.CommitPending(*s, false);
  im.ledger.ForgetSession(session_id);
  im.pipeline->EndSession(session_id);
}

bool CascadeCoordinator::WaitIdle(std::chrono::milliseconds timeout) {
  Impl& im = *impl_;
  std::unique_lock lock(im.idle_mu);
  return im.idle_cv.wait_for(lock, timeout, [&] {
    return im.outstanding.load() == 0 && im.running.load() == 0 && im.queue.size() == 0;
  });
}

void CascadeCoordinator::Shutdown() {
  Impl& im = *impl_;
  std::call_once(im.shutdown_once, [&] {
    im.accepting = false;
    for (const JobRef& j : im.queue.Close()) {
      im.Resolve(j.slot, std::nullopt, SkipReason::kShutdown, "the service shut down before the LLM call");
    }
    for (auto& t : im.workers) t.join();
  });
}

CascadeStats CascadeCoordinator::stats() const {
  CascadeStats s;
  {
    std::lock_guard lock(impl_->stats_mu);
    s = impl_->stats;
  }
  s.tokens_total = impl_->ledger.Total();
  s.tokens_today = impl_->ledger.Today();
  s.queued = static_cast<int>(impl_->queue.size());
  s.running = impl_->running.load();
  return s;
}

std::int64_t CascadeCoordinator::session_tokens(const std::string& session_id) const {
  return impl_->ledger.Session(session_id);
}

}  // namespace locomem::agent::cascade
