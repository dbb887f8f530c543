// The stages around the worker pool: speech recognition before it, and the
// NoMem fast path beside it (prediction_logic.h).
#include <spdlog/spdlog.h>

#include "locomem/prediction/prediction_logic.h"

namespace locomem::prediction {
namespace {

constexpr char kFastPathBackend[] = "local";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

Status PredictionLogic::EnqueueSpoken(std::shared_ptr<PendingEvent> p) {
  AdmissionControl::Queue queue;
  queue.pending = speech_.pending();
  queue.session_queued = speech_.QueuedFor(p->lane.session_id);
  ShedReason why{};
  auto admitted = speech_admission_.Admit(*p->call.request.deadline, p->lane.tenant, queue, &why);
  if (!admitted.ok()) {
    metrics_.CountShedEvent(ShedReasonName(why));
    return admitted.status();
  }
  auto ticket = std::make_shared<AdmissionControl::Ticket>(std::move(admitted).value());
  if (options_.decisions) HashInputs(*p->request, p->call);
  // The event's place in its session's line, held (without a worker) while it is recognised.
  auto gate = executor_.SubmitGated(p->lane, [this, p] { RunTurn(*p); });
  if (!gate.ok()) {
    speech_admission_.Finish(*ticket, -1.0);
    metrics_.CountShedEvent(ShedReasonName(ShedReason::kQueueFull));
    return gate.status();
  }
  std::shared_ptr<SessionExecutor::Gate> held = std::move(gate).value();
  const Status queued =
      speech_.Submit(p->lane, [this, p, ticket, held] { RecognizeTurn(*p, *ticket, *held); });
  if (!queued.ok()) {
    p->abandoned = true;
    held->Open();
    speech_admission_.Finish(*ticket, -1.0);
    metrics_.CountShedEvent(ShedReasonName(ShedReason::kSpeechBusy));
    return ::locomem::Overloaded(
        "speech recognition is busy (" + std::to_string(speech_.pending()) +
        " spoken events waiting, server.speech_max_queued); retry later or send the command as text");
  }
  return Status::Ok();
}

void PredictionLogic::RecognizeTurn(PendingEvent& p, AdmissionControl::Ticket& ticket,
                                    SessionExecutor::Gate& gate) {
  const auto started = Clock::now();
  bool ran = false;
  if (Status in_time = speech_admission_.Start(ticket, started); !in_time.ok()) {
    metrics_.CountShedEvent(ShedReasonName(ShedReason::kSpeechBusy));
    p.prepared = std::move(in_time);
  } else if (p.ctx.cancelled && p.ctx.cancelled()) {
    p.prepared = Cancelled("the caller cancelled the request before it was recognised");
  } else if (Clock::now() >= *p.call.request.deadline) {
    p.prepared = DeadlineExceeded("the deadline expired while the spoken command waited for recognition");
  } else {
    auto heard = agent_->Recognize(p.event, p.call);
    ran = true;
    if (heard.ok()) {
      p.asr_ms = *heard;
      p.call.audio.clear();  // heard: the worker predicts the transcript
    } else {
      p.prepared = heard.status();
    }
  }
  speech_admission_.Finish(ticket, ran ? SecondsSince(started) : -1.0);
  if (p.prepared.ok()) {
    // The wait for a worker starts now: recognition time is not waiting
    // time (a late arrival still counts, as for a text event).
    ShedReason why{};
    auto worker_ticket = AdmitToWorkers(p, &why);
    if (worker_ticket.ok()) {
      p.ticket = std::move(worker_ticket).value();
    } else {
      p.prepared = worker_ticket.status();
    }
  }
  gate.Open();
}

Status PredictionLogic::FastPathOrShed(PendingEvent& p, const Status& shed) {
  if (fast_paths_.fetch_add(1) >= options_.executor.workers) {
    fast_paths_.fetch_sub(1);
    return shed;
  }
  // No memory is read or written and the session's counters stay as they
  // are, so the answer may run beside the session's queued events.
  if (options_.decisions) HashInputs(*p.request, p.call);
  agent::PredictOptions call = std::move(p.call);
  call.backend = kFastPathBackend;
  call.wait_for_llm = false;
  call.request.condition = agent::Condition::kNoMem;
  call.request.defer_store = true;
  auto result = RunPrediction(*p.request, std::move(p.event), std::move(call), p.ctx, p.request_id);
  fast_paths_.fetch_sub(1);
  metrics_.CountFastPath();
  if (result.ok()) {
    result->set_degraded(true);
    result->set_fallback_reason(
        "overloaded: answered at once without memory, not stored (server.overload_action: fast_path); " +
        shed.message());
    auto* t = result->add_timings();
    t->set_stage("queue");
    t->set_ms(0.0);
  }
  p.done(std::move(result));
  return Status::Ok();
}

}  // namespace locomem::prediction
