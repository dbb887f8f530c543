#include "locomem/prediction/grpc_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <type_traits>

#include "locomem/prediction/request_decoding.h"
#include "locomem/prediction/stream_writer.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::prediction {
namespace {

using transport::ToGrpcStatus;
using ResultStream = grpc::ServerReaderWriter<v1::PredictResult, grpc::ByteBuffer>;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What an error result echoes of its request (not the frames: they can be megabytes).
struct EventKey {
  std::string event_id, session_id;
  double timestamp = 0.0;
};

v1::PredictResult ErrorResult(const EventKey& key, const Status& s) {
  v1::PredictResult r;
  r.set_event_id(key.event_id);
  r.set_session_id(key.session_id);
  r.set_timestamp(key.timestamp);
  auto* e = r.mutable_error();
  e->set_code(static_cast<int>(s.code()));
  e->set_status(std::string(StatusCodeName(s.code())));
  e->set_message(s.message());
  return r;
}

int MethodIndex(std::string_view method) {
  const auto* service = v1::PredictRequest::descriptor()->file()->FindServiceByName("PredictionService");
  return service->FindMethodByName(std::string(method))->index();
}

}  // namespace

PredictionGrpcService::PredictionGrpcService(PredictionLogic& logic, PredictionMetrics& metrics,
                                             std::shared_ptr<const security::ServerSecurity> security,
                                             StreamWriter::Options streams, CallLimits calls)
    : logic_(logic),
      metrics_(metrics),
      security_(std::move(security)),
      streams_(streams),
      watchdog_(std::clamp(streams.stall_timeout / 4, std::chrono::milliseconds(10),
                           std::chrono::milliseconds(1000))),
      call_slots_(calls.max_calls_per_principal),
      first_message_(calls.first_message_timeout) {
  DecodeRequestsHere("Predict", &PredictionGrpcService::PredictOwned);
  DecodeRequestsHere("GetSession", &PredictionGrpcService::GetSession);
  DecodeRequestsHere("EndSession", &PredictionGrpcService::EndSession);
  DecodeRequestsHere("SubmitFeedback", &PredictionGrpcService::SubmitFeedback);
  // Same for the stream; the handler's type is the generated code's own
  // (grpc::internal, as in the generated WithStreamedUnaryMethod_* classes).
  MarkMethodStreamed(
      MethodIndex("StreamPredict"),
      new grpc::internal::BidiStreamingHandler<PredictionGrpcService, grpc::ByteBuffer, v1::PredictResult>(
          [](PredictionGrpcService* self, grpc::ServerContext* ctx, ResultStream* stream) {
            return self->ServeStream(ctx, stream);
          },
          this));
}

template <class Request, class Reply>
void PredictionGrpcService::DecodeRequestsHere(
    std::string_view rpc,
    grpc::Status (PredictionGrpcService::*handler)(grpc::ServerContext*, Request*, Reply*)) {
  // A "streamed unary" handler reads the one request as bytes; the wire
  // protocol stays unary for clients.
  MarkMethodStreamed(MethodIndex(rpc),
                     new grpc::internal::StreamedUnaryHandler<grpc::ByteBuffer, Reply>(
                         [this, rpc, handler](grpc::ServerContext* ctx,
                                              grpc::ServerUnaryStreamer<grpc::ByteBuffer, Reply>* call) {
                           const auto start = Clock::now();
                           // Token and role before the message is read: a caller without
                           // them holds this thread no longer than its headers took. One with
                           // them holds it within its share of the threads, and no longer
                           // than the first-message timeout.
                           CallSlots::Slot slot;
                           if (auto checked = Precheck(ctx, rpc, start, &slot); !checked.ok()) return checked;
                           grpc::ByteBuffer bytes;
                           const std::uint64_t timer = first_message_.Arm(ctx);
                           const bool read = call->Read(&bytes);
                           if (first_message_.Disarm(timer)) {
                             metrics_.CountError("grpc", StatusCode::kDeadlineExceeded);
                             return ToGrpcStatus(
                                 RequestTimeout("the request message did not arrive within " +
                                                std::to_string(first_message_.timeout().count()) +
                                                " ms of its headers (server.grpc_first_message_timeout_ms)"));
                           }
                           if (!read) return ToGrpcStatus(Cancelled("the request never arrived"));
                           std::remove_const_t<Request> request;
                           if (const Status decoded = DecodeRequest(bytes, request); !decoded.ok()) {
                             // Only an authenticated caller learns what is wrong with its bytes.
                             if (auto admitted = Admit(ctx, rpc, "", start); !admitted.ok())
                               return ToGrpcStatus(admitted);
                             return Finish(ctx, rpc, decoded, start);
                           }
                           Reply reply;
                           grpc::Status status = (this->*handler)(ctx, &request, &reply);
                           // The last message: gRPC sends it with the status in one batch
                           // (one wake-up of the client instead of two). Such a Write only
                           // queues (returns true); a failed send shows in the call's end.
                           if (status.ok() && !call->Write(reply, grpc::WriteOptions().set_last_message()))
                             status = ToGrpcStatus(Cancelled("the reply could not be sent"));
                           return status;
                         }));
}

CallContext PredictionGrpcService::ContextOf(grpc::ServerContext* ctx) const {
  CallContext c;
  c.transport = "grpc";
  const auto system_deadline = ctx->deadline();
  if (system_deadline != std::chrono::system_clock::time_point::max()) {
    // gRPC gives the deadline on the system clock; the pipeline uses steady time.
    const auto remaining = system_deadline - std::chrono::system_clock::now();
    c.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(remaining);
  }
  c.cancelled = [ctx] { return ctx->IsCancelled(); };
  return c;
}

grpc::Status PredictionGrpcService::Finish(grpc::ServerContext* ctx, std::string_view rpc,
                                           const Status& status, Clock::time_point start) {
  // A shed or capped call may come back: say when (as the rate limits do).
  if (status.code() == StatusCode::kResourceExhausted) ctx->AddTrailingMetadata("retry-after", "1");
  metrics_.ObserveGrpc(rpc, status.code(), SecondsSince(start));
  if (!status.ok()) metrics_.CountError("grpc", status.code());
  return ToGrpcStatus(status);
}

grpc::Status PredictionGrpcService::Precheck(grpc::ServerContext* ctx, std::string_view rpc,
                                             Clock::time_point start, CallSlots::Slot* slot) {
  auto caller = security_->Precheck(ctx, std::string("/locomem.v1.PredictionService/") + std::string(rpc));
  Status checked = caller.status();
  if (caller.ok()) {
    auto taken = call_slots_.Take(caller->name);
    if (taken.ok()) {
      *slot = std::move(taken).value();
    } else {
      ctx->AddTrailingMetadata("retry-after", "1");
      checked = taken.status();
    }
  }
  if (!checked.ok()) {
    metrics_.ObserveGrpc(rpc, checked.code(), SecondsSince(start));
    metrics_.CountError("grpc", checked.code());
  }
  return ToGrpcStatus(checked);
}

Status PredictionGrpcService::Admit(grpc::ServerContext* ctx, std::string_view rpc,
                                    std::string_view session_id, Clock::time_point start, CallContext* call) {
  auto caller =
      security_->Admit(ctx, std::string("/locomem.v1.PredictionService/") + std::string(rpc), session_id);
  if (!caller.ok()) {
    metrics_.ObserveGrpc(rpc, caller.status().code(), SecondsSince(start));
    metrics_.CountError("grpc", caller.status().code());
    return caller.status();
  }
  if (call != nullptr)
    call->principal = std::make_shared<const security::Principal>(std::move(caller).value());
  return Status::Ok();
}

grpc::Status PredictionGrpcService::Predict(grpc::ServerContext* ctx, const v1::PredictRequest* request,
                                            v1::PredictResult* reply) {
  v1::PredictRequest copy = *request;
  return PredictOwned(ctx, &copy, reply);
}

grpc::Status PredictionGrpcService::PredictOwned(grpc::ServerContext* ctx, v1::PredictRequest* request,
                                                 v1::PredictResult* reply) {
  const auto start = Clock::now();
  CallContext call = ContextOf(ctx);
  if (auto admitted = Admit(ctx, "Predict", request->session_id(), start, &call); !admitted.ok())
    return ToGrpcStatus(admitted);
  auto result = logic_.Predict(std::move(*request), std::move(call));
  if (result.ok()) *reply = std::move(result).value();
  return Finish(ctx, "Predict", result.status(), start);
}

grpc::Status PredictionGrpcService::ServeStream(grpc::ServerContext* ctx, ResultStream* stream) {
  CallSlots::Slot slot;  // a stream holds its thread (and slot) while it is open
  if (auto checked = Precheck(ctx, "StreamPredict", Clock::now(), &slot); !checked.ok()) return checked;
  metrics_.StreamOpened();
  const std::string peer = ctx->peer();
  // Results are written by the stream's own writer thread: a client that
  // stops reading stalls that thread only, and is cancelled (stream_writer.h).
  StreamWriter writer(
      streams_, [stream](const v1::PredictResult& r) { return stream->Write(r); },
      [this, ctx, peer](StreamCancelReason reason) {
        metrics_.CountStreamCancelled(StreamCancelReasonName(reason));
        spdlog::warn(
            "StreamPredict from {} cancelled: {}", peer,
            reason == StreamCancelReason::kStalled
                ? "a result could not be written for " + std::to_string(streams_.stall_timeout.count()) +
                      " ms (the client does not read; server.stream_stall_timeout_ms)"
                : std::to_string(streams_.max_queued) +
                      " results waited for the client to read them (server.stream_max_queued_results)");
        ctx->TryCancel();
      });
  watchdog_.Watch(&writer);
  grpc::ByteBuffer bytes;
  std::uint64_t events = 0;
  while (!writer.cancelled() && stream->Read(&bytes)) {
    ++events;
    const auto start = Clock::now();
    v1::PredictRequest request;
    if (const Status decoded = DecodeRequest(bytes, request); !decoded.ok()) {
      // Answered in the stream like any refused event; only an authenticated
      // caller learns what is wrong with its bytes.
      auto admitted = Admit(ctx, "StreamPredict", "", start);
      const Status refusal = admitted.ok() ? decoded : admitted;
      if (admitted.ok()) {
        metrics_.ObserveGrpc("StreamPredict", refusal.code(), SecondsSince(start));
        metrics_.CountError("grpc", refusal.code());
      }
      writer.Deliver(
          ErrorResult(EventKey{request.event_id(), request.session_id(), request.timestamp()}, refusal));
      continue;
    }
    // Each event is bounded by the stream's deadline when the client set one,
    // else by the logic's default timeout.
    CallContext c = ContextOf(ctx);
    c.transport = "grpc-stream";
    c.on_revision = [&writer](v1::PredictResult r) { writer.DeliverRevision(std::move(r)); };
    const EventKey key{request.event_id(), request.session_id(), request.timestamp()};
    // Per event: a refused event is answered with its error, the stream stays open.
    if (auto admitted = Admit(ctx, "StreamPredict", request.session_id(), start, &c); !admitted.ok()) {
      writer.Deliver(ErrorResult(key, admitted));
      continue;
    }
    // One stream cannot take the whole queue: past its share, events are shed.
    if (writer.outstanding() >= streams_.max_outstanding) {
      metrics_.CountShedEvent(ShedReasonName(ShedReason::kStreamCap));
      const Status shed =
          ResourceExhausted("the stream has " + std::to_string(writer.outstanding()) +
                            " events outstanding (server.stream_max_outstanding_events); retry later");
      metrics_.ObserveGrpc("StreamPredict", shed.code(), SecondsSince(start));
      metrics_.CountError("grpc", shed.code());
      writer.Deliver(ErrorResult(key, shed));
      continue;
    }
    writer.Added();
    const Status queued =
        logic_.PredictAsync(std::move(request), c, [this, &writer, key, start](Result<v1::PredictResult> r) {
          const Status s = r.status();
          metrics_.ObserveGrpc("StreamPredict", s.code(), SecondsSince(start));
          if (!s.ok()) metrics_.CountError("grpc", s.code());
          writer.Deliver(r.ok() ? std::move(r).value() : ErrorResult(key, s));
          writer.Done();
        });
    if (!queued.ok()) {
      metrics_.ObserveGrpc("StreamPredict", queued.code(), SecondsSince(start));
      metrics_.CountError("grpc", queued.code());
      writer.Deliver(ErrorResult(key, queued));
      writer.Done();
    }
  }
  // The references captured by queued events must stay valid until they ran.
  writer.WaitAll();
  writer.Close();
  watchdog_.Forget(&writer);
  metrics_.StreamClosed();
  spdlog::debug("stream closed after {} events (cancelled={})", events, ctx->IsCancelled());
  if (writer.cancelled() && !ctx->IsCancelled()) return ToGrpcStatus(Cancelled("the stream broke"));
  return grpc::Status::OK;
}

grpc::Status PredictionGrpcService::GetSession(grpc::ServerContext* ctx, const v1::GetSessionRequest* request,
                                               v1::GetSessionResponse* reply) {
  const auto start = Clock::now();
  if (auto admitted = Admit(ctx, "GetSession", request->session_id(), start); !admitted.ok())
    return ToGrpcStatus(admitted);
  auto r = logic_.GetSession(*request, ContextOf(ctx));
  if (r.ok()) *reply = std::move(r).value();
  return Finish(ctx, "GetSession", r.status(), start);
}

grpc::Status PredictionGrpcService::EndSession(grpc::ServerContext* ctx, const v1::EndSessionRequest* request,
                                               v1::EndSessionResponse* reply) {
  const auto start = Clock::now();
  if (auto admitted = Admit(ctx, "EndSession", request->session_id(), start); !admitted.ok())
    return ToGrpcStatus(admitted);
  auto r = logic_.EndSession(*request, ContextOf(ctx));
  if (r.ok()) *reply = std::move(r).value();
  return Finish(ctx, "EndSession", r.status(), start);
}

grpc::Status PredictionGrpcService::SubmitFeedback(grpc::ServerContext* ctx,
                                                   const v1::FeedbackRequest* request,
                                                   v1::FeedbackResponse* reply) {
  const auto start = Clock::now();
  CallContext call = ContextOf(ctx);
  if (auto admitted = Admit(ctx, "SubmitFeedback", request->session_id(), start, &call); !admitted.ok())
    return ToGrpcStatus(admitted);
  auto r = logic_.SubmitFeedback(*request, call);
  if (r.ok()) *reply = std::move(r).value();
  return Finish(ctx, "SubmitFeedback", r.status(), start);
}

}  // namespace locomem::prediction
