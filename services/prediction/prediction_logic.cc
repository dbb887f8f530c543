#include "prediction_logic.h"

#include <spdlog/spdlog.h>

#include <cinttypes>
#include <cstdio>
#include <future>
#include <random>

#include "locomem/agent/event.h"
#include "locomem/agent/speech/hearing.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/security/server_security.h"
#include "locomem/service/convert.h"
#include "result_convert.h"

namespace locomem::prediction {
namespace {

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Status ValidateShape(const v1::PredictRequest& r) {
  LOCOMEM_RETURN_IF_ERROR(agent::ValidateEventFields(r.session_id(), r.timestamp(), r.command(),
                                                     /*has_audio=*/!r.audio().empty()));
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

}  // namespace

PredictionLogic::PredictionLogic(LogicOptions options, BackendSet backends, MemoryLink& memory,
                                 PredictionMetrics& metrics)
    : options_(std::move(options)),
      backends_(std::move(backends)),
      memory_(memory),
      metrics_(metrics),
      instance_tag_(std::random_device{}() ^ (static_cast<std::uint64_t>(std::random_device{}()) << 32)),
      executor_(options_.executor) {
  for (const auto& [name, backend] : backends_.perception) {
    pipelines_.emplace(
        name, std::make_unique<agent::Pipeline>(options_.pipeline, backend, backends_.text_embedder,
                                                backends_.image_embedder, memory_.memory(), backends_.guard));
  }
}

PredictionLogic::~PredictionLogic() {
  Shutdown();
}

void PredictionLogic::Shutdown() {
  executor_.Shutdown();
  // Queued LLM revisions are resolved (streams get their final revision).
  if (backends_.cascade) backends_.cascade->Shutdown();
}

std::size_t PredictionLogic::SessionStateCount() {
  std::size_t n = 0;
  for (auto& [name, p] : pipelines_) {
    p->EvictIdleSessions();
    n += p->SessionCount();
  }
  return n;
}

std::string PredictionLogic::NewRequestId() {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%08" PRIx64 "-%06" PRIu64, instance_tag_ & 0xffffffffu,
                request_counter_.fetch_add(1) + 1);
  return buf;
}

Clock::time_point PredictionLogic::EffectiveDeadline(const CallContext& ctx) const {
  const auto fallback = Clock::now() + options_.default_timeout;
  if (!ctx.deadline) return fallback;
  return *ctx.deadline;
}

Status PredictionLogic::CheckEventTime(const v1::PredictRequest& r, const CallContext& ctx) const {
  if (r.replay() && ctx.principal && ctx.principal->role < security::Role::kAdmin)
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

Status PredictionLogic::PredictAsync(v1::PredictRequest request, CallContext ctx, Callback done) {
  return Enqueue(std::move(request), std::move(ctx), std::move(done), /*may_run_here=*/false);
}

Status PredictionLogic::Enqueue(v1::PredictRequest request, CallContext ctx, Callback done,
                                bool may_run_here) {
  LOCOMEM_RETURN_IF_ERROR(ValidateShape(request));
  LOCOMEM_RETURN_IF_ERROR(CheckEventTime(request, ctx));
  LOCOMEM_RETURN_IF_ERROR(CheckImageSizes(request, options_.frame_limits));
  if (!request.audio().empty()) {
    // Refused before queueing: an oversized utterance takes no queue slot.
    LOCOMEM_RETURN_IF_ERROR(agent::speech::CheckAudioSize(request.audio(), options_.audio_limits));
    if (!backends_.recognizer) return FailedPrecondition(backends_.recognizer_missing);
  }
  const std::string backend = request.backend().empty() ? options_.default_backend : request.backend();
  if (const auto missing = backends_.unavailable.find(backend); missing != backends_.unavailable.end())
    return FailedPrecondition(missing->second);
  if (!pipelines_.contains(backend) && !(backend == "cascade" && backends_.cascade)) {
    std::string known;
    for (const auto& [name, p] : pipelines_) known += (known.empty() ? "" : ", ") + name;
    if (backends_.cascade) known += ", cascade";
    return InvalidArgument("backend: '" + backend +
                           "' is not configured on this server (available: " + known + ")");
  }
  if (ctx.principal) {
    const std::string& ns = request.namespace_().empty() ? options_.pipeline.ns : request.namespace_();
    LOCOMEM_RETURN_IF_ERROR(security::ServerSecurity::CheckNamespace(*ctx.principal, ns));
  }
  const auto deadline = EffectiveDeadline(ctx);
  const auto queued_at = Clock::now();
  const std::string session_id = request.session_id();
  auto req = std::make_shared<v1::PredictRequest>(std::move(request));
  if (req->event_id().empty()) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "evt-%016" PRIx64 "-%" PRIu64, instance_tag_,
                  request_counter_.fetch_add(1) + 1);
    req->set_event_id(buf);
  }
  const std::string request_id = NewRequestId();
  auto task = [this, req, ctx = std::move(ctx), done = std::move(done), backend, request_id, deadline,
               queued_at] {
    const double queue_ms = MsSince(queued_at);
    Result<v1::PredictResult> result = Cancelled("the caller cancelled the request");
    if (ctx.cancelled && ctx.cancelled()) {
      result = Cancelled("the caller cancelled the request before it ran");
    } else if (Clock::now() >= deadline) {
      result = DeadlineExceeded("the deadline expired while the event waited behind earlier events (" +
                                std::to_string(static_cast<int>(queue_ms)) + " ms queued)");
    } else {
      result = RunPrediction(*req, ctx, backend, request_id, deadline);
      if (result.ok()) {
        auto* t = result->add_timings();
        t->set_stage("queue");
        t->set_ms(queue_ms);
      }
    }
    if (!result.ok()) {
      spdlog::info("request_id={} transport={} session={} event={} failed: {}", request_id, ctx.transport,
                   req->session_id(), req->event_id(), result.status().ToString());
    }
    done(std::move(result));
  };
  return may_run_here ? executor_.RunHereOrSubmit(session_id, std::move(task))
                      : executor_.Submit(session_id, std::move(task));
}

Result<v1::PredictResult> PredictionLogic::Predict(v1::PredictRequest request, CallContext ctx) {
  auto promise = std::make_shared<std::promise<Result<v1::PredictResult>>>();
  auto future = promise->get_future();
  LOCOMEM_RETURN_IF_ERROR(Enqueue(
      std::move(request), std::move(ctx),
      [promise](Result<v1::PredictResult> r) { promise->set_value(std::move(r)); }, /*may_run_here=*/true));
  return future.get();
}

Result<v1::PredictResult> PredictionLogic::RunPrediction(const v1::PredictRequest& request,
                                                         const CallContext& ctx, const std::string& backend,
                                                         const std::string& request_id,
                                                         Clock::time_point deadline) {
  const auto decode_start = Clock::now();
  LOCOMEM_ASSIGN_OR_RETURN(agent::Frames frames, DecodeRequestFrames(request, options_.frame_limits));
  const double decode_ms = MsSince(decode_start);

  agent::Event event;
  event.session_id = request.session_id();
  event.event_id = request.event_id();
  event.timestamp = request.timestamp();
  event.command = request.command();
  event.frames = std::move(frames);
  double asr_ms = -1;
  if (!request.audio().empty()) {
    const auto asr_start = Clock::now();
    agent::speech::RecognizeOptions ro;
    ro.deadline = deadline;
    const Status heard =
        agent::speech::Hear(event, request.audio(), *backends_.recognizer, options_.audio_limits, ro);
    metrics_.speech().Observe(heard, event.heard, MsSince(asr_start) / 1000.0);
    LOCOMEM_RETURN_IF_ERROR(heard);
    asr_ms = MsSince(asr_start);
  }

  agent::RequestOptions opts;
  if (request.condition() != v1::CONDITION_UNSPECIFIED)
    opts.condition = ConditionFromProto(request.condition());
  if (request.disable_guard()) opts.guard_enabled = false;
  if (!request.namespace_().empty()) opts.ns = request.namespace_();
  opts.deadline = deadline;
  if (ctx.principal && ctx.principal->scoped()) {
    opts.may_read_memory = [who = ctx.principal](const LtmEvent& e) { return MayRead(*who, e); };
  }

  // Known to be down: NoMem without touching the store (the pipeline itself
  // degrades when a memory call fails in the middle of a prediction).
  const bool memory_down = !memory_.reachable();
  const agent::Condition wanted = opts.condition.value_or(options_.pipeline.condition);
  if (memory_down && wanted != agent::Condition::kNoMem) opts.condition = agent::Condition::kNoMem;
  // An event older than its session's newest is refused by the pipeline
  // right after its STM read, before any other work.

  // The cascade: the local answer first, the LLM's revision behind it
  // (streams get it through ctx.on_revision; unary calls may wait for it).
  std::uint32_t revision = 0;
  bool provisional = false;
  std::string revision_note;
  Result<agent::PredictionResult> r = Internal("no prediction");
  if (backend == "cascade") {
    if (ctx.on_revision) {
      agent::cascade::CascadeListener listener;
      listener.on_revision = [sink = ctx.on_revision, request_id](const agent::cascade::Revision& rv) {
        v1::PredictResult o = PredictResultToProto(rv.result);
        o.set_request_id(request_id);
        o.set_revision(rv.revision);
        o.set_provisional(false);
        o.set_revision_note(rv.note);
        sink(std::move(o));
      };
      auto a = backends_.cascade->Predict(std::move(event), opts, std::move(listener));
      if (!a.ok()) return a.status();
      provisional = a->revision_pending;
      if (a->skip)
        revision_note = "no LLM revision (" + std::string(agent::cascade::SkipReasonName(*a->skip)) + ")";
      r = std::move(a->result);
    } else {
      // Leave the caller time to receive the answer before its own deadline.
      agent::RequestOptions uo = opts;
      const auto remaining = deadline - Clock::now();
      if (remaining > Clock::duration::zero())
        uo.deadline = deadline - std::min<Clock::duration>(std::chrono::milliseconds(100), remaining / 10);
      auto u = backends_.cascade->PredictUnary(std::move(event), uo, request.wait_for_llm());
      if (!u.ok()) return u.status();
      revision = u->revision;
      revision_note = u->revision_note;
      r = std::move(u->result);
    }
  } else {
    r = pipelines_.at(backend)->Predict(std::move(event), opts);
  }
  if (!r.ok()) {
    // Event ids are unique over the whole store: whoever holds the id, the
    // caller learns only that it is taken (never whose it is).
    if (r.status().code() == StatusCode::kAlreadyExists)
      return Status(StatusCode::kAlreadyExists,
                    "event_id '" + request.event_id() +
                        "' is already in use; send another id, or none to have one generated");
    return r.status();
  }
  if (memory_down && wanted != agent::Condition::kNoMem) {
    r->degraded = true;
    if (r->fallback_reason.empty())
      r->fallback_reason = "memory store unreachable: answered without memory (NoMem)";
  }
  metrics_.ObservePrediction(*r);
  v1::PredictResult out = PredictResultToProto(*r);
  out.set_request_id(request_id);
  out.set_revision(revision);
  out.set_provisional(provisional);
  if (!revision_note.empty()) out.set_revision_note(revision_note);
  auto* t = out.add_timings();
  t->set_stage("decode");
  t->set_ms(decode_ms);
  if (asr_ms >= 0) {
    auto* a = out.add_timings();
    a->set_stage("asr");
    a->set_ms(asr_ms);
  }
  spdlog::info(
      "request_id={} transport={} session={} event={} backend={} mode=\"{}\" confidence={:.3f} "
      "clarity={:.3f} "
      "refined={} guard_override={} degraded={} total_ms={:.1f}",
      request_id, ctx.transport, out.session_id(), out.event_id(), out.backend(),
      out.perception().mode_name(), out.perception().scores().confidence(), out.clarity(), out.refined(),
      out.guard().overridden(), out.degraded(), [&] {
        for (const auto& timing : r->timings)
          if (timing.stage == "total") return timing.ms;
        return 0.0;
      }());
  return out;
}

Result<v1::GetSessionResponse> PredictionLogic::GetSession(const v1::GetSessionRequest& request,
                                                           const CallContext& ctx) {
  // The same rules as an event's session id: an id no event could have is a
  // bad request (INVALID_ARGUMENT), not an unknown session (NOT_FOUND).
  LOCOMEM_RETURN_IF_ERROR(agent::ValidateSessionId(request.session_id()));
  memory::CallOptions opts;
  opts.deadline = EffectiveDeadline(ctx);
  LOCOMEM_ASSIGN_OR_RETURN(const StmContext stm,
                           memory_.memory()->GetStmContext(request.session_id(), std::nullopt, opts));
  // As of its newest entry a live session always has one entry in its window,
  // so an empty context means the session does not exist (or was ended).
  if (stm.entries.empty()) return NotFound("session '" + request.session_id() + "' has no short-term memory");
  v1::GetSessionResponse out;
  out.set_session_id(request.session_id());
  for (const auto& e : stm.entries) service::ToProto(e, out.add_entries());
  for (const auto& l : stm.lines) out.add_lines(l);
  return out;
}

Result<v1::EndSessionResponse> PredictionLogic::EndSession(const v1::EndSessionRequest& request,
                                                           const CallContext& ctx) {
  LOCOMEM_RETURN_IF_ERROR(agent::ValidateSessionId(request.session_id()));
  memory::CallOptions opts;
  opts.deadline = EffectiveDeadline(ctx);
  // The cascade writes its pending record first, so the clear removes it too.
  if (backends_.cascade) backends_.cascade->EndSession(request.session_id());
  LOCOMEM_ASSIGN_OR_RETURN(const bool existed, memory_.memory()->ClearSession(request.session_id(), opts));
  for (auto& [name, p] : pipelines_) p->EndSession(request.session_id());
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
    const auto named = ModeFromName(request.confirmed_mode_name());
    if (!named)
      return InvalidArgument("confirmed_mode_name: '" + request.confirmed_mode_name() + "' is not a mode");
    if (mode && *mode != *named)
      return InvalidArgument("confirmed_mode and confirmed_mode_name name different modes");
    mode = named;
  }
  if (!mode) return InvalidArgument("confirmed_mode is missing");
  memory::CallOptions opts;
  opts.deadline = EffectiveDeadline(ctx);
  // The event must be one the caller may reach: its own session (the
  // request's, when it names one) and namespace. Any other event answers
  // exactly as an id that does not exist, so a caller learns nothing about
  // other tenants' events.
  const std::string not_found = "no LTM event with id '" + request.event_id() + "'";
  auto stored = memory_.memory()->GetLtmEvent(request.event_id(), opts);
  if (!stored.ok()) {
    if (stored.status().code() == StatusCode::kNotFound) return NotFound(not_found);
    return stored.status();
  }
  if ((!request.session_id().empty() && stored->session_id != request.session_id()) ||
      (ctx.principal && !MayRead(*ctx.principal, *stored)))
    return NotFound(not_found);
  LOCOMEM_ASSIGN_OR_RETURN(const LtmEvent labelled,
                           memory_.memory()->LabelLtmEvent(request.event_id(), *mode, opts));
  spdlog::info("feedback event={} confirmed_mode=\"{}\"", labelled.id, ModeName(*mode));
  v1::FeedbackResponse out;
  out.set_event_id(labelled.id);
  out.set_confirmed_mode(static_cast<v1::LocomotionMode>(static_cast<int>(*mode)));
  return out;
}

}  // namespace locomem::prediction
