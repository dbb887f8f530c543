#include "locomem/prediction/grpc_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>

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
      first_message_(calls.first_message_timeout),
      blocking_(calls.session_call_threads) {
  ServeOnCallbacks<v1::PredictRequest, v1::PredictResult>("Predict", &PredictionGrpcService::StartPredict);
  ServeOnCallbacks<v1::GetSessionRequest, v1::GetSessionResponse>("GetSession",
                                                                  &PredictionGrpcService::StartGetSession);
  ServeOnCallbacks<v1::EndSessionRequest, v1::EndSessionResponse>("EndSession",
                                                                  &PredictionGrpcService::StartEndSession);
  ServeOnCallbacks<v1::FeedbackRequest, v1::FeedbackResponse>("SubmitFeedback",
                                                              &PredictionGrpcService::StartFeedback);
  // The stream reads requests as bytes too; the handler's type is the
  // generated code's own (grpc::internal, as in the generated
  // WithStreamedUnaryMethod_* classes).
  MarkMethodStreamed(
      MethodIndex("StreamPredict"),
      new grpc::internal::BidiStreamingHandler<PredictionGrpcService, grpc::ByteBuffer, v1::PredictResult>(
          [](PredictionGrpcService* self, grpc::ServerContext* ctx, ResultStream* stream) {
            return self->ServeStream(ctx, stream);
          },
          this));
}

template <class Request, class Reply>
void PredictionGrpcService::ServeOnCallbacks(std::string_view rpc, Body<Request, Reply> body) {
  using Reactor = internal::UnaryReactor<Reply>;
  const int index = MethodIndex(rpc);
  // Registered as a stream first: that method type makes gRPC hand the call
  // over when its headers arrive, before the message is read. The wire
  // protocol stays unary for clients. The sync handler is then replaced.
  MarkMethodStreamed(index,
                     new grpc::internal::StreamedUnaryHandler<grpc::ByteBuffer, Reply>(
                         [](grpc::ServerContext*, grpc::ServerUnaryStreamer<grpc::ByteBuffer, Reply>*) {
                           return grpc::Status(grpc::StatusCode::INTERNAL, "not served here");
                         }));
  MarkMethodCallback(
      index,
      new grpc::internal::CallbackBidiHandler<grpc::ByteBuffer, Reply>(
          [this, rpc,
           body](grpc::CallbackServerContext* ctx) -> grpc::ServerBidiReactor<grpc::ByteBuffer, Reply>* {
            const auto start = Clock::now();
            return new Reactor(
                ctx, first_message_,
                // Token and role before the message is read: a caller without
                // them costs no thread and no read. One with them holds a call
                // slot (its share of the calls) while the call lasts.
                [this, rpc, start](grpc::ServerContextBase* c, CallSlots::Slot* slot) {
                  return Precheck(c, rpc, start, slot);
                },
                [this, rpc, start](grpc::ServerContextBase* c, const Status& status) {
                  return Finish(c, rpc, status, start);
                },
                [this, rpc, body, start](grpc::ByteBuffer& bytes, const internal::UnaryCall& unary,
                                         internal::Responder<Reply> respond) {
                  Request request;
                  if (const Status decoded = DecodeRequest(bytes, request); !decoded.ok()) {
                    // Only an authenticated caller learns what is wrong with its bytes.
                    const Status admitted = Admit(unary.ctx, rpc, "", start);
                    respond(admitted.ok() ? decoded : admitted);
                    return;
                  }
                  // The token was checked with the headers; the session and the
                  // rate limits need the request.
                  CallContext call = ContextOf(unary);
                  if (const Status admitted = Admit(unary.ctx, rpc, request.session_id(), start, &call);
                      !admitted.ok()) {
                    respond(admitted);
                    return;
                  }
                  (this->*body)(std::move(request), std::move(call), std::move(respond));
                });
          }));
}

CallContext PredictionGrpcService::ContextOf(grpc::ServerContextBase* ctx) const {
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

CallContext PredictionGrpcService::ContextOf(const internal::UnaryCall& unary) const {
  CallContext c = ContextOf(unary.ctx);
  // A worker may look after the call has ended: it asks the call's flag,
  // which outlives the call, not its context.
  c.cancelled = [gone = unary.gone] { return gone->load(); };
  return c;
}

grpc::Status PredictionGrpcService::Finish(grpc::ServerContextBase* ctx, std::string_view rpc,
                                           const Status& status, Clock::time_point start) {
  // A shed or capped call may come back: say when (as the rate limits do).
  if (status.code() == StatusCode::kResourceExhausted) ctx->AddTrailingMetadata("retry-after", "1");
  metrics_.ObserveGrpc(rpc, status.code(), SecondsSince(start));
  if (!status.ok()) metrics_.CountError("grpc", status.code());
  return ToGrpcStatus(status);
}

Status PredictionGrpcService::Precheck(grpc::ServerContextBase* ctx, std::string_view rpc,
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
  return checked;
}

Status PredictionGrpcService::Admit(grpc::ServerContextBase* ctx, std::string_view rpc,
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

void PredictionGrpcService::StartPredict(v1::PredictRequest request, CallContext call,
                                         internal::Responder<v1::PredictResult> respond) {
  // Answered from the worker that ran the event (or its latest-start
  // timer); the call holds no thread meanwhile.
  const Status queued = logic_.PredictUnaryAsync(
      std::move(request), std::move(call),
      [respond](Result<v1::PredictResult> result) { respond.Answer(std::move(result)); });
  if (!queued.ok()) respond(queued);
}

grpc::Status PredictionGrpcService::ServeStream(grpc::ServerContext* ctx, ResultStream* stream) {
  CallSlots::Slot slot;  // a stream holds its thread (and slot) while it is open
  if (auto checked = Precheck(ctx, "StreamPredict", Clock::now(), &slot); !checked.ok())
    return ToGrpcStatus(checked);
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

template <class Reply>
void PredictionGrpcService::RunBlocking(std::function<Result<Reply>()> work,
                                        internal::Responder<Reply> respond) {
  blocking_.Submit([work = std::move(work), respond = std::move(respond)] { respond.Answer(work()); });
}

void PredictionGrpcService::StartGetSession(v1::GetSessionRequest request, CallContext call,
                                            internal::Responder<v1::GetSessionResponse> respond) {
  RunBlocking<v1::GetSessionResponse>([this, request = std::move(request),
                                       call = std::move(call)] { return logic_.GetSession(request, call); },
                                      std::move(respond));
}

void PredictionGrpcService::StartEndSession(v1::EndSessionRequest request, CallContext call,
                                            internal::Responder<v1::EndSessionResponse> respond) {
  RunBlocking<v1::EndSessionResponse>([this, request = std::move(request),
                                       call = std::move(call)] { return logic_.EndSession(request, call); },
                                      std::move(respond));
}

void PredictionGrpcService::StartFeedback(v1::FeedbackRequest request, CallContext call,
                                          internal::Responder<v1::FeedbackResponse> respond) {
  RunBlocking<v1::FeedbackResponse>([this, request = std::move(request),
                                     call = std::move(call)] { return logic_.SubmitFeedback(request, call); },
                                    std::move(respond));
}

}  // namespace locomem::prediction
