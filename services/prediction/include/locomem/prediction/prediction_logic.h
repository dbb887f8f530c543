// The one service-logic class of locomem-prediction. The gRPC service and the
// REST gateway are thin adapters around it: both hand it the same request
// messages and get the same results, so a behaviour is tested once here.
//
// Predictions run on a SessionExecutor: events of one session in arrival
// order, sessions in parallel on `workers` threads, principals in turn (one
// tenant's burst cannot starve another). A spoken event is first recognised
// on the speech stage (its own executor and admission, niced threads) while
// its place in its session's line is held; only then does it take a worker.
// An event that cannot start within its decision budget is shed, or with
// OverloadAction::kFastPath answered at once without memory. Each session's STM lives
// in the memory store under its own id, so sessions never see each other's
// memory. When the memory store is unreachable, predictions are answered in
// NoMem with `degraded = true` instead of failing.
//
// The agent (agent::Agent) does the predicting, sessions and feedback; this
// class converts protobuf, sets deadlines, serialises sessions on the
// executor and tells the agent when memory is known to be unreachable.
//
// Ownership: owns the agent and the executor; borrows the MemoryLink and
// the metrics, which must outlive it. Thread safety: all methods may be
// called concurrently.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "locomem/agent/agent.h"
#include "locomem/agent/frames.h"
#include "locomem/ids.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/prediction/admission_control.h"
#include "locomem/prediction/arrival_lateness.h"
#include "locomem/prediction/deadline_timer.h"
#include "locomem/prediction/decision_access.h"
#include "locomem/prediction/memory_link.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/prediction/session_executor.h"
#include "locomem/security/token_store.h"
#include "locomem/status.h"
#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {

using Clock = std::chrono::steady_clock;

/// Which capture times a prediction accepts, relative to the server's wall clock.
struct ClockPolicy {
  double max_future_seconds = 300;  ///< server.max_clock_skew_seconds (always applied)
  double max_age_seconds = 0;       ///< server.max_event_age_seconds; 0 = no bound; not for replays
};

struct LogicOptions {
  agent::FrameLimits frame_limits;
  std::chrono::milliseconds default_timeout{30000};  ///< when the caller sets no deadline
  /// Decision budget, overload action and caps (admission_control.h);
  /// `workers` is taken from `executor`. The default budget is none (the
  /// deadline alone); the service sets server.decision_budget_ms.
  AdmissionControl::Options admission;
  /// The budget counts from the event's capture: time a live event spent
  /// before it arrived, beyond its session's usual (arrival_lateness.h),
  /// is taken off its budget. Replays are never counted.
  bool budget_from_capture = true;
  SessionExecutor::Options executor;
  /// The speech stage's threads (one per decoder) and queue bound; its
  /// admission takes the caps and overload action of `admission`, and
  /// `speech_budget` as its budget (0 = the deadline alone).
  SessionExecutor::Options speech{.workers = 2, .max_pending = 64, .shard_count = 16, .thread_nice = 10};
  std::chrono::milliseconds speech_budget{1000};
  ClockPolicy clock;
  /// Where every answer's decision record goes (docs/DECISIONS.md); null: none kept.
  std::shared_ptr<memory::DecisionRecorder> decisions;
  std::string config_hash;     ///< copied into every record
  std::string config_version;  ///< copied into every record
  /// Which answers keep their grid and audio bytes beside the record.
  memory::KeepInputs keep_inputs = memory::KeepInputs::kNone;
  /// Where feedback is linked to the decision it corrects; null: nowhere.
  std::shared_ptr<DecisionAccess> decision_access;
};

/// What a transport knows about the call.
struct CallContext {
  std::optional<Clock::time_point> deadline;  ///< the caller's deadline, if any
  std::function<bool()> cancelled;            ///< optional: true once the caller went away
  std::string transport = "grpc";             ///< "grpc" or "http", for logs
  /// Streams only: receives the cascade's revision (revision 1) of an event
  /// whose result had provisional = true, on an internal thread; it may come
  /// before `done` delivered that result (the stream orders them). Null =
  /// unary semantics (PredictRequest.wait_for_llm).
  std::function<void(v1::PredictResult)> on_revision;
  /// The authenticated caller (null: no access control, e.g. embedding
  /// tests). Its namespace patterns limit the namespaces a call may use, and
  /// its session and namespace patterns what it may read of shared memory:
  /// retrieved events of other sessions are redacted, feedback on them is
  /// NOT_FOUND (docs/SECURITY.md, authorization model).
  std::shared_ptr<const security::Principal> principal;
};

class PredictionLogic {
 public:
  using Callback = std::function<void(Result<v1::PredictResult>)>;

  PredictionLogic(LogicOptions options, std::unique_ptr<agent::Agent> agent, MemoryLink& memory,
                  PredictionMetrics& metrics);
  ~PredictionLogic();
  PredictionLogic(const PredictionLogic&) = delete;
  PredictionLogic& operator=(const PredictionLogic&) = delete;

  /// Checks the request and queues it behind the earlier events of its
  /// session. On OK, `done` is called exactly once on a worker thread (results
  /// of one session in submission order), or, for a fast-path answer
  /// (OverloadAction::kFastPath), on the calling thread before this returns
  /// and possibly ahead of the session's queued events. On error (invalid request,
  /// overload, shutting down) `done` is never called.
  Status PredictAsync(v1::PredictRequest request, CallContext ctx, Callback done);
  /// PredictAsync for a caller that waits for this one answer (a unary gRPC
  /// call): an event admitted but not started by its latest start is
  /// answered then (RESOURCE_EXHAUSTED), not when its turn comes.
  Status PredictUnaryAsync(v1::PredictRequest request, CallContext ctx, Callback done);
  /// Blocking form of PredictAsync, bounded by the call's deadline
  /// (DEADLINE_EXCEEDED when no result came in time). The event runs on the calling thread
  /// when its session has nothing queued, no other session waits and a
  /// worker slot is free (no hand-off to a worker and back), else on a
  /// worker as PredictAsync.
  Result<v1::PredictResult> Predict(v1::PredictRequest request, CallContext ctx);

  /// The session's STM (newest first). NOT_FOUND when it has no entries.
  Result<v1::GetSessionResponse> GetSession(const v1::GetSessionRequest& request, const CallContext& ctx);
  /// Clears the session's STM and its clarity-threshold cycle counter.
  Result<v1::EndSessionResponse> EndSession(const v1::EndSessionRequest& request, const CallContext& ctx);
  /// Stores the confirmed mode of an earlier event as an LTM label.
  Result<v1::FeedbackResponse> SubmitFeedback(const v1::FeedbackRequest& request, const CallContext& ctx);

  /// Finishes every accepted event, then refuses new ones (UNAVAILABLE).
  void Shutdown();

  [[nodiscard]] std::size_t pending() const { return executor_.pending(); }
  /// True while an admitted event waits past its latest start (its decision
  /// budget or deadline): the instance is not answering in time.
  [[nodiscard]] bool Overloaded() const;
  /// Sessions with per-session state in the agent's pipelines, after forgetting
  /// those idle past the STM idle-eviction time (PipelineConfig::session_idle_eviction).
  std::size_t SessionStateCount() { return agent_->SessionStateCount(); }
  [[nodiscard]] const LogicOptions& options() const { return options_; }

 private:
  /// How a caller waits for its answer.
  enum class Waiting {
    kInTurn,      ///< a stream: results in each session's order, answered in turn
    kAsync,       ///< one answer, by callback: "no" at the latest start
    kThisThread,  ///< one answer, blocking: "no" at the latest start; may run on the caller's thread
  };
  /// The body of PredictAsync, PredictUnaryAsync and Predict.
  Status Enqueue(v1::PredictRequest request, CallContext ctx, Callback done, Waiting waiting);

  /// An accepted event on its way through the stages.
  struct PendingEvent {
    std::shared_ptr<v1::PredictRequest> request;
    agent::Event event;
    agent::PredictOptions call;
    CallContext ctx;
    Callback done;
    std::string request_id;
    SessionExecutor::Lane lane;
    Clock::time_point queued_at;
    /// How much later than its session's recent events it arrived (budget spent before arrival).
    std::chrono::microseconds late{0};
    /// Whoever sets it first answers the event: its turn, or the late-start
    /// timer (a blocking caller is told "no" when its latest start passes).
    std::atomic<bool> claimed{false};
    double asr_ms = -1.0;  ///< the speech stage's recognition
    /// Not OK: the speech stage refused or failed the event; it is answered
    /// with this in its turn, without running.
    Status prepared;
    /// The speech stage could not take it after all: Enqueue failed, `done` must not be called.
    bool abandoned = false;
    std::shared_ptr<AdmissionControl::Ticket> ticket;  ///< the worker stage's
  };
  /// The worker stage's admission; a shed event is counted.
  Result<std::shared_ptr<AdmissionControl::Ticket>> AdmitToWorkers(const PendingEvent& p, ShedReason* why);
  /// The event's turn on a worker: runs it, or answers why it cannot run.
  void RunTurn(PendingEvent& p);
  /// The late-start timer of a blocking caller's event: sheds it now unless its turn came.
  void AnswerLate(const std::weak_ptr<PendingEvent>& weak);
  /// A spoken event: recognised on the speech stage, then predicted in its
  /// session's turn (same contract as Enqueue).
  Status EnqueueSpoken(std::shared_ptr<PendingEvent> p);
  /// The speech stage's job for `p`; opens `gate` when done.
  void RecognizeTurn(PendingEvent& p, AdmissionControl::Ticket& ticket, SessionExecutor::Gate& gate);
  /// OverloadAction::kFastPath: answers `p` now, without memory and without
  /// storing it (degraded), when fewer than `workers` fast paths run;
  /// otherwise returns `shed`.
  Status FastPathOrShed(PendingEvent& p, const Status& shed);
  /// Decodes the frames into `event` and has the agent predict it.
  Result<v1::PredictResult> RunPrediction(const v1::PredictRequest& request, agent::Event event,
                                          agent::PredictOptions call, const CallContext& ctx,
                                          const std::string& request_id);
  [[nodiscard]] Clock::time_point EffectiveDeadline(const CallContext& ctx) const;
  /// Where the request's decision record goes and what the service knows of it.
  void SetDecisionContext(const CallContext& ctx, agent::PredictOptions& call) const;
  /// The SHA-256 of the grid and audio, for the decision record.
  void HashInputs(const v1::PredictRequest& request, agent::PredictOptions& call) const;
  /// The event's time against ClockPolicy, and `replay` against the caller's role.
  [[nodiscard]] Status CheckEventTime(const v1::PredictRequest& request, const CallContext& ctx) const;

  LogicOptions options_;
  std::unique_ptr<agent::Agent> agent_;
  MemoryLink& memory_;
  PredictionMetrics& metrics_;
  IdGenerator request_ids_{"req"};
  AdmissionControl admission_;         // budgets, caps, the events waiting for a worker
  AdmissionControl speech_admission_;  // the same for recognition
  ArrivalLateness arrival_;            // each live session's arrival baseline
  std::atomic<int> fast_paths_{0};     // fast-path answers running now
  SessionExecutor executor_;           // its workers use the members above
  SessionExecutor speech_;             // shut down first, its jobs open gates of executor_
  DeadlineTimer late_answers_;         // last: destroyed first, its callbacks use the members above
};

}  // namespace locomem::prediction
