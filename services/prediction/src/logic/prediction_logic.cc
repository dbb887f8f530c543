#include "locomem/prediction/prediction_logic.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <future>

#include "locomem/agent/event.h"
#include "locomem/digest.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/security/server_security.h"
#include "locomem/service/convert.h"
#include "locomem/service/result_convert.h"

namespace locomem::prediction {
namespace {

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The request's event without its frames (decoded on the session's worker).
agent::Event EventOf(const v1::PredictRequest& r) {
  agent::Event e;
  e.session_id = r.session_id();
  e.event_id = r.event_id();
  e.timestamp = r.timestamp();
  e.command = r.command();
  return e;
}

Status ValidateShape(const v1::PredictRequest& r, const agent::Event& event) {
  LOCOMEM_RETURN_IF_ERROR(agent::ValidateEvent(event, /*has_audio=*/!r.audio().empty()));
  if (!r.namespace_().empty()) LOCOMEM_RETURN_IF_ERROR(agent::ValidateNamespace(r.namespace_()));
  if (r.grid().empty() && r.frames_size() == 0)
    return InvalidArgument("no image: set 'grid' (one 3x3 grid) or 'frames' (nine frames)");
  if (!r.grid().empty() && r.frames_size() > 0)
    return InvalidArgument("set either 'grid' or 'frames', not both");
  if (r.frames_size() > 0 && r.frames_size() != agent::kFrameCount)
    return InvalidArgument("frames: expected " + std::to_string(agent::kFrameCount) + " frames, got " +
                           std::to_string(r.frames_size()));
  if (!v1::Condition_IsValid(r.condition()))
    return InvalidArgument("condition: unknown value " + std::to_string(r.condition()));
  return Status::Ok();
}

// The per-image byte limit, checked before the event is queued so that an
// oversized request takes no queue slot (the decoder checks it again for its
// other callers).
Status CheckImageSizes(const v1::PredictRequest& r, const agent::FrameLimits& limits) {
  if (!r.grid().empty()) return agent::CheckEncodedSize(r.grid(), limits, "grid");
  for (int i = 0; i < r.frames_size(); ++i) {
    LOCOMEM_RETURN_IF_ERROR(agent::CheckEncodedSize(
        r.frames(i), limits, "frame " + std::to_string(i + 1) + " of " + std::to_string(r.frames_size())));
  }
  return Status::Ok();
}

Result<agent::Frames> DecodeRequestFrames(const v1::PredictRequest& r, const agent::FrameLimits& limits) {
  if (!r.grid().empty()) return agent::DecodeGrid(r.grid(), limits);
  std::vector<std::string> frames(r.frames().begin(), r.frames().end());
  return agent::DecodeFrames(frames, limits);
}

/// True when `who` may read `event` (its session and namespace are in scope).
bool MayRead(const security::Principal& who, const LtmEvent& event) {
  return who.MaySession(event.session_id) &&
         who.MayNamespace(event.ns.empty() ? memory::kDefaultNamespace : event.ns);
}

/// The agent call of a request (its deadline and memory state are set when it runs).
agent::PredictOptions CallOf(v1::PredictRequest& r, const CallContext& ctx) {
  agent::PredictOptions call;
  call.backend = r.backend();
  call.audio = std::move(*r.mutable_audio());
  call.wait_for_llm = r.wait_for_llm();
  call.reply_margin = true;
  agent::RequestOptions& opts = call.request;
  if (r.condition() != v1::CONDITION_UNSPECIFIED) opts.condition = service::ConditionFromProto(r.condition());
  if (r.disable_guard()) opts.guard_enabled = false;
  if (!r.namespace_().empty()) opts.ns = r.namespace_();
  if (ctx.principal && ctx.principal->scoped()) {
    opts.may_read_memory = [who = ctx.principal](const LtmEvent& e) { return MayRead(*who, e); };
  }
  return call;
}

AdmissionControl::Options AdmissionOptions(const LogicOptions& o) {
  AdmissionControl::Options a = o.admission;
  a.workers = o.executor.workers;
  return a;
}

// Recognition waits for a decoder no longer than the speech budget; a missed
// budget is "speech_busy" (no fast path: there is no command to answer yet).
AdmissionControl::Options SpeechAdmissionOptions(const LogicOptions& o) {
  AdmissionControl::Options a = o.admission;
  a.decision_budget = o.speech_budget;
  a.initial_run_estimate = std::chrono::milliseconds(500);
  a.workers = o.speech.workers;
  a.stage = "recognition of the spoken command";
  a.late_reason = ShedReason::kSpeechBusy;
  a.budget_key = "server.speech_budget_ms";
  a.budget_includes_run = false;  // the longest wait for a decoder
  if (a.overload == OverloadAction::kFastPath) a.overload = OverloadAction::kShed;
  return a;
}

}  // namespace

PredictionLogic::PredictionLogic(LogicOptions options, std::unique_ptr<agent::Agent> agent,
                                 MemoryLink& memory, PredictionMetrics& metrics)
    : options_(std::move(options)),
      agent_(std::move(agent)),
      memory_(memory),
      metrics_(metrics),
      admission_(AdmissionOptions(options_)),
      speech_admission_(SpeechAdmissionOptions(options_)),
      executor_(options_.executor),
      speech_(options_.speech) {}

PredictionLogic::~PredictionLogic() {
  Shutdown();
}

void PredictionLogic::Shutdown() {
  speech_.Shutdown();  // its jobs open the gates of events waiting in executor_
  executor_.Shutdown();
  agent_->Shutdown();
}

Clock::time_point PredictionLogic::EffectiveDeadline(const CallContext& ctx) const {
  const auto fallback = Clock::now() + options_.default_timeout;
  if (!ctx.deadline) return fallback;
  return *ctx.deadline;
}

Status PredictionLogic::CheckEventTime(const v1::PredictRequest& r, const CallContext& ctx) const {
  if (r.replay() && ctx.principal &&
      !security::Allows(ctx.principal->role, security::Capability::kAdminister))
    return PermissionDenied("replay: '" + ctx.principal->name +
                            "' may not replay recordings (a replay needs role admin)");
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const ClockPolicy& p = options_.clock;
  char buf[400];
  if (r.timestamp() > now + p.max_future_seconds) {
    std::snprintf(buf, sizeof buf,
                  "timestamp: %.15g is %.6g s ahead of the server clock (%.15g); events may be at most %g s "
                  "ahead (server.max_clock_skew_seconds)",
                  r.timestamp(), r.timestamp() - now, now, p.max_future_seconds);
    return InvalidArgument(buf);
  }
  if (!r.replay() && p.max_age_seconds > 0 && r.timestamp() < now - p.max_age_seconds) {
    std::snprintf(
        buf, sizeof buf,
        "timestamp: %.15g is %.6g s behind the server clock (%.15g); live events may be at most %g s "
        "old (server.max_event_age_seconds); send a recording with replay = true (role admin)",
        r.timestamp(), now - r.timestamp(), now, p.max_age_seconds);
    return InvalidArgument(buf);
  }
  return Status::Ok();
}

void PredictionLogic::SetDecisionContext(const CallContext& ctx, agent::PredictOptions& call) const {
  memory::DecisionContext& d = call.request.decision_context;
  call.request.decisions = options_.decisions;
  d.principal = ctx.principal ? ctx.principal->name : std::string();
  d.received_at = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  d.config_hash = options_.config_hash;
  d.config_version = options_.config_version;
}

void PredictionLogic::HashInputs(const v1::PredictRequest& request, agent::PredictOptions& call) const {
  memory::DecisionContext& d = call.request.decision_context;
  // The grid as received: one image, or the frames' bytes one after another.
  std::string frames;
  if (request.grid().empty())
    for (const auto& f : request.frames()) frames += f;
  const std::string& grid = request.grid().empty() ? frames : request.grid();
  if (!grid.empty()) d.grid_sha256 = Sha256Hex(grid);
  if (!call.audio.empty()) d.audio_sha256 = Sha256Hex(call.audio);
  d.keep_inputs = options_.keep_inputs;
  if (options_.keep_inputs != memory::KeepInputs::kNone) {
    // The record takes them if its outcome falls under the policy.
    auto kept = std::make_shared<memory::DecisionInputs>();
    kept->grid = grid;
    kept->audio = call.audio;
    d.inputs = std::move(kept);
    if (request.grid().empty())
      for (const auto& f : request.frames()) d.frame_sizes.push_back(static_cast<std::int64_t>(f.size()));
    d.frame_working_side = options_.frame_limits.working_side;
  }
}

Status PredictionLogic::PredictAsync(v1::PredictRequest request, CallContext ctx, Callback done) {
  return Enqueue(std::move(request), std::move(ctx), std::move(done), Waiting::kInTurn);
}

Status PredictionLogic::PredictUnaryAsync(v1::PredictRequest request, CallContext ctx, Callback done) {
  return Enqueue(std::move(request), std::move(ctx), std::move(done), Waiting::kAsync);
}

Status PredictionLogic::Enqueue(v1::PredictRequest request, CallContext ctx, Callback done, Waiting waiting) {
  agent::Event event = EventOf(request);
  LOCOMEM_RETURN_IF_ERROR(ValidateShape(request, event));
  LOCOMEM_RETURN_IF_ERROR(CheckEventTime(request, ctx));
  LOCOMEM_RETURN_IF_ERROR(CheckImageSizes(request, options_.frame_limits));
  // Refused before queueing: an oversized utterance or an unknown backend takes no queue slot.
  agent::PredictOptions call = CallOf(request, ctx);
  LOCOMEM_RETURN_IF_ERROR(agent_->CheckCall(call));
  if (ctx.principal) {
    const std::string& ns =
        request.namespace_().empty() ? agent_->config().pipeline.ns : request.namespace_();
    LOCOMEM_RETURN_IF_ERROR(security::ServerSecurity::CheckNamespace(*ctx.principal, ns));
  }
  call.request.deadline = EffectiveDeadline(ctx);
  if (options_.decisions) SetDecisionContext(ctx, call);
  if (event.event_id.empty()) event.event_id = agent_->NewEventId();
  auto p = std::make_shared<PendingEvent>();
  p->lane = SessionExecutor::Lane{event.session_id, ctx.principal ? ctx.principal->name : std::string()};
  p->event = std::move(event);
  p->call = std::move(call);
  p->ctx = std::move(ctx);
  p->done = std::move(done);
  p->request_id = request_ids_.Next();
  p->queued_at = Clock::now();
  // Only capture times on a wall clock say how long an event took to come:
  // not a replay's, and not when the service does not check them against its clock.
  if (options_.budget_from_capture && !request.replay() && options_.clock.max_age_seconds > 0) {
    const double age_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
        request.timestamp();
    p->late = arrival_.Observe(p->lane.session_id,
                               std::chrono::microseconds(static_cast<std::int64_t>(age_s * 1e6)));
  }
  p->request = std::make_shared<v1::PredictRequest>(std::move(request));
  if (!p->call.audio.empty()) return EnqueueSpoken(std::move(p));

  ShedReason why{};
  auto ticket = AdmitToWorkers(*p, &why);
  if (!ticket.ok()) {
    if (why == ShedReason::kWouldStartLate && options_.admission.overload == OverloadAction::kFastPath)
      return FastPathOrShed(*p, ticket.status());
    return ticket.status();
  }
  p->ticket = std::move(ticket).value();
  // Hashed once admitted: a shed event costs no more than its checks.
  if (options_.decisions) HashInputs(*p->request, p->call);
  // A caller of one answer (unary, REST) hears "no" when its event's latest
  // start passes, not when its turn finally comes. Streams keep each
  // session's results in order, so theirs are answered in turn.
  if (waiting != Waiting::kInTurn && options_.admission.overload != OverloadAction::kQueue &&
      options_.admission.decision_budget.count() > 0 && p->ticket->start_by < *p->call.request.deadline)
    late_answers_.At(p->ticket->start_by,
                     [this, weak = std::weak_ptr<PendingEvent>(p)] { AnswerLate(weak); });
  auto task = [this, p] { RunTurn(*p); };
  const SessionExecutor::Lane lane = p->lane;
  const Status queued = waiting == Waiting::kThisThread ? executor_.RunHereOrSubmit(lane, std::move(task))
                                                        : executor_.Submit(lane, std::move(task));
  if (!queued.ok() && !p->claimed.exchange(true)) {
    admission_.Finish(*p->ticket, -1.0);  // refused: the task never runs
    metrics_.CountShedEvent(ShedReasonName(ShedReason::kQueueFull));
  }
  return queued;
}

Result<std::shared_ptr<AdmissionControl::Ticket>> PredictionLogic::AdmitToWorkers(const PendingEvent& p,
                                                                                  ShedReason* why) {
  AdmissionControl::Queue queue;
  queue.pending = executor_.pending();
  queue.session_queued = executor_.QueuedFor(p.lane.session_id);
  auto admitted = admission_.Admit(*p.call.request.deadline, p.lane.tenant, queue, why, p.late);
  if (!admitted.ok()) {
    metrics_.CountShedEvent(ShedReasonName(*why));
    return admitted.status();
  }
  return std::make_shared<AdmissionControl::Ticket>(std::move(admitted).value());
}

void PredictionLogic::AnswerLate(const std::weak_ptr<PendingEvent>& weak) {
  const auto p = weak.lock();
  if (!p || p->claimed.exchange(true)) return;               // it started, or was answered, meanwhile
  Status late = admission_.Start(*p->ticket, Clock::now());  // leaves the ledger
  if (late.ok())
    late = ::locomem::Overloaded("the event could not start within its decision budget; retry later");
  admission_.Finish(*p->ticket, -1.0);
  metrics_.CountShedEvent(ShedReasonName(ShedReason::kStartedLate));
  p->done(std::move(late));
}

void PredictionLogic::RunTurn(PendingEvent& p) {
  if (p.abandoned) return;               // Enqueue failed for it: the caller already has its error
  if (p.claimed.exchange(true)) return;  // the late-start timer answered it
  const auto started = Clock::now();
  const double queue_ms = MsSince(p.queued_at);
  const std::string event_id = p.event.event_id;
  bool ran = false;
  Result<v1::PredictResult> result = Cancelled("the caller cancelled the request");
  if (!p.prepared.ok()) {
    result = p.prepared;  // the speech stage's refusal or failure
  } else if (const Status in_time = admission_.Start(*p.ticket, started); !in_time.ok()) {
    metrics_.CountShedEvent(ShedReasonName(ShedReason::kStartedLate));
    result = in_time;
  } else if (p.ctx.cancelled && p.ctx.cancelled()) {
    result = Cancelled("the caller cancelled the request before it ran");
  } else if (Clock::now() >= *p.call.request.deadline) {
    result = DeadlineExceeded("the deadline expired while the event waited behind earlier events (" +
                              std::to_string(static_cast<int>(queue_ms)) + " ms queued)");
  } else {
    result = RunPrediction(*p.request, std::move(p.event), std::move(p.call), p.ctx, p.request_id);
    ran = true;
    if (result.ok()) {
      auto* t = result->add_timings();
      t->set_stage("queue");
      t->set_ms(queue_ms);
      if (p.asr_ms >= 0) {
        auto* a = result->add_timings();
        a->set_stage("asr");
        a->set_ms(p.asr_ms);
      }
    }
  }
  if (!result.ok()) {
    spdlog::info("request_id={} transport={} session={} event={} failed: {}", p.request_id, p.ctx.transport,
                 p.request->session_id(), event_id, result.status().ToString());
  }
  if (p.ticket)
    admission_.Finish(*p.ticket, ran ? std::chrono::duration<double>(Clock::now() - started).count() : -1.0);
  p.done(std::move(result));
}

Result<v1::PredictResult> PredictionLogic::Predict(v1::PredictRequest request, CallContext ctx) {
  const auto deadline = EffectiveDeadline(ctx);
  auto promise = std::make_shared<std::promise<Result<v1::PredictResult>>>();
  auto future = promise->get_future();
  LOCOMEM_RETURN_IF_ERROR(Enqueue(
      std::move(request), std::move(ctx),
      [promise](Result<v1::PredictResult> r) { promise->set_value(std::move(r)); }, Waiting::kThisThread));
  // The caller waits no longer than its deadline; the event still runs (or
  // is dropped as expired) on its worker, and its result is discarded.
  if (future.wait_until(deadline) == std::future_status::timeout)
    return DeadlineExceeded("no result within the call's deadline: the event was still queued or running");
  return future.get();
}

bool PredictionLogic::Overloaded() const {
  const auto now = Clock::now();
  return admission_.Late(now) || speech_admission_.Late(now);
}

Result<v1::PredictResult> PredictionLogic::RunPrediction(const v1::PredictRequest& request,
                                                         agent::Event event, agent::PredictOptions call,
                                                         const CallContext& ctx,
                                                         const std::string& request_id) {
  const auto decode_start = Clock::now();
  LOCOMEM_ASSIGN_OR_RETURN(event.frames, DecodeRequestFrames(request, options_.frame_limits));
  const double decode_ms = MsSince(decode_start);
  // Known to be down: the agent answers NoMem without touching the store (it
  // also degrades when a memory call fails in the middle of a prediction).
  call.request.memory_unreachable = !memory_.reachable();
  // Streams get the cascade's LLM revision through the listener.
  agent::cascade::CascadeListener listener;
  if (ctx.on_revision) {
    listener.on_revision = [sink = ctx.on_revision, request_id](const agent::cascade::Revision& rv) {
      v1::PredictResult o = service::PredictResultToProto(rv.result);
      o.set_request_id(request_id);
      o.set_revision(rv.revision);
      o.set_provisional(false);
      o.set_revision_note(rv.note);
      sink(std::move(o));
    };
  }
  const std::string event_id = event.event_id;
  auto answer = agent_->Predict(std::move(event), call, std::move(listener));
  if (!answer.ok()) {
    // Event ids are unique over the whole store: whoever holds the id, the
    // caller learns only that it is taken (never whose it is).
    if (answer.status().code() == StatusCode::kAlreadyExists)
      return Status(
          StatusCode::kAlreadyExists,
          "event_id '" + event_id + "' is already in use; send another id, or none to have one generated");
    return answer.status();
  }
  const agent::PredictionResult& r = answer->result;
  metrics_.ObservePrediction(r);
  v1::PredictResult out = service::PredictResultToProto(r);
  out.set_request_id(request_id);
  out.set_revision(answer->revision);
  out.set_provisional(answer->provisional);
  if (!answer->revision_note.empty()) out.set_revision_note(answer->revision_note);
  auto* t = out.add_timings();
  t->set_stage("decode");
  t->set_ms(decode_ms);
  if (answer->asr_ms >= 0) {
    auto* a = out.add_timings();
    a->set_stage("asr");
    a->set_ms(answer->asr_ms);
  }
  spdlog::info(
      "request_id={} transport={} session={} event={} backend={} mode=\"{}\" confidence={:.3f} "
      "clarity={:.3f} "
      "refined={} guard_override={} degraded={} total_ms={:.1f}",
      request_id, ctx.transport, out.session_id(), out.event_id(), out.backend(),
      out.perception().mode_name(), out.perception().scores().confidence(), out.clarity(), out.refined(),
      out.guard().overridden(), out.degraded(), [&] {
        for (const auto& timing : r.timings)
          if (timing.stage == "total") return timing.ms;
        return 0.0;
      }());
  return out;
}

Result<v1::GetSessionResponse> PredictionLogic::GetSession(const v1::GetSessionRequest& request,
                                                           const CallContext& ctx) {
  LOCOMEM_ASSIGN_OR_RETURN(const StmContext stm,
                           agent_->Session(request.session_id(), EffectiveDeadline(ctx)));
  v1::GetSessionResponse out;
  out.set_session_id(request.session_id());
  for (const auto& e : stm.entries) service::ToProto(e, out.add_entries());
  for (const auto& l : stm.lines) out.add_lines(l);
  return out;
}

Result<v1::EndSessionResponse> PredictionLogic::EndSession(const v1::EndSessionRequest& request,
                                                           const CallContext& ctx) {
  LOCOMEM_ASSIGN_OR_RETURN(const bool existed,
                           agent_->EndSession(request.session_id(), EffectiveDeadline(ctx)));
  arrival_.Forget(request.session_id());
  v1::EndSessionResponse out;
  out.set_existed(existed);
  return out;
}

Result<v1::FeedbackResponse> PredictionLogic::SubmitFeedback(const v1::FeedbackRequest& request,
                                                             const CallContext& ctx) {
  if (request.event_id().empty()) return InvalidArgument("event_id is empty");
  std::optional<Mode> mode;
  if (request.confirmed_mode() != v1::LOCOMOTION_MODE_UNSPECIFIED) {
    if (!v1::LocomotionMode_IsValid(request.confirmed_mode()))
      return InvalidArgument("confirmed_mode: unknown value " + std::to_string(request.confirmed_mode()));
    mode = static_cast<Mode>(static_cast<int>(request.confirmed_mode()));
  }
  if (!request.confirmed_mode_name().empty()) {
    const auto named = service::ModeFromSpelling(request.confirmed_mode_name());
    if (!named)
      return InvalidArgument("confirmed_mode_name: '" + request.confirmed_mode_name().substr(0, 64) +
                             "' is not a mode (e.g. STAIR_ASCENSION or \"Stair Ascension\")");
    if (mode && *mode != *named)
      return InvalidArgument("confirmed_mode and confirmed_mode_name name different modes");
    mode = named;
  }
  if (!mode) return InvalidArgument("confirmed_mode is missing");
  // The event must be one the caller may reach: its own session (the
  // request's, when it names one) and namespace.
  agent::Agent::FeedbackScope scope;
  scope.session_id = request.session_id();
  if (ctx.principal)
    scope.may_read_memory = [who = ctx.principal](const LtmEvent& e) { return MayRead(*who, e); };
  LOCOMEM_ASSIGN_OR_RETURN(const LtmEvent labelled,
                           agent_->Feedback(request.event_id(), *mode, scope, EffectiveDeadline(ctx)));
  spdlog::info("feedback event={} confirmed_mode=\"{}\"", labelled.id, ModeName(*mode));
  if (options_.decision_access) {
    // The label is what the memory learns from; the link is what a review
    // reads. A link that fails leaves the label in place.
    auto linked = options_.decision_access->LinkFeedback(labelled.ns, labelled.id, *mode,
                                                         ctx.principal ? ctx.principal->name : std::string());
    if (!linked.ok() && linked.status().code() != StatusCode::kUnimplemented)
      spdlog::warn("feedback on event {} not linked to its decision record: {}", labelled.id,
                   linked.status().ToString());
  }
  v1::FeedbackResponse out;
  out.set_event_id(labelled.id);
  out.set_confirmed_mode(static_cast<v1::LocomotionMode>(static_cast<int>(*mode)));
  return out;
}

}  // namespace locomem::prediction
