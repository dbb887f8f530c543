// gRPC adapter: locomem.v1.PredictionService on top of PredictionLogic.
//
// Unary calls hold no thread: they are served on gRPC's callback API
// (unary_reactor.h), a prediction is answered by the worker that ran it, and
// the session calls' memory work runs on a small pool. StreamPredict
// reads events on its own thread and queues each one on its session's strand;
// results are written as they complete (in order per session, sessions
// interleaved) by the stream's own writer thread, so that no worker waits for
// a client (stream_writer.h: a stream whose client stops reading is cancelled). A failed event does not end
// the stream: its result carries `error`. When the stream breaks, events already queued still run (their
// results are stored in STM/LTM even if they can no longer be sent), and every
// result that was sent was stored before it was sent.
//
// Requests arrive as bytes and are parsed by the service (request_decoding.h),
// so that a malformed one (invalid UTF-8 in a string field) gets
// INVALID_ARGUMENT naming the field, not gRPC's bare INTERNAL. Clients see
// the same unary and streaming RPCs.
//
// Thread safety: gRPC calls the methods concurrently; the class only holds
// references to thread-safe collaborators.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <string_view>

#include "locomem/prediction/blocking_pool.h"
#include "locomem/prediction/call_guard.h"
#include "locomem/prediction/prediction_logic.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/prediction/stream_writer.h"
#include "locomem/prediction/unary_reactor.h"
#include "locomem/security/server_security.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace locomem::prediction {

/// Bounds on the calls one principal holds open (call_guard.h).
struct CallLimits {
  std::size_t max_calls_per_principal = 192;               ///< 0 = no cap
  std::chrono::milliseconds first_message_timeout{10000};  ///< unary calls; 0 = none
  /// Threads for the blocking part of GetSession, EndSession and
  /// SubmitFeedback (predictions run on the logic's workers).
  int session_call_threads = 4;
};

class PredictionGrpcService final : public v1::PredictionService::Service {
 public:
  /// Every handler first passes the call through `security`->Admit() (token,
  /// role, session patterns, rate limits; StreamPredict: per event) and reads
  /// or stores nothing when refused. `security` must outlive the service.
  PredictionGrpcService(PredictionLogic& logic, PredictionMetrics& metrics,
                        std::shared_ptr<const security::ServerSecurity> security,
                        StreamWriter::Options streams = {}, CallLimits calls = {});

 private:
  /// What a unary method does once its request is decoded and its caller
  /// admitted (`call` carries the principal): answer through `respond`, now
  /// or later from any thread.
  template <class Request, class Reply>
  using Body = void (PredictionGrpcService::*)(Request, CallContext, internal::Responder<Reply>);
  /// Serves unary `rpc` on gRPC's callback API (unary_reactor.h): the token
  /// is checked when the headers arrive, the request is read as bytes and
  /// decoded here (a failure is the call's status, told only to an
  /// authenticated caller), the session and rate limits are checked
  /// (Admit), then `body` runs. No thread is held while a call waits for its
  /// message or its answer.
  template <class Request, class Reply>
  void ServeOnCallbacks(std::string_view rpc, Body<Request, Reply> body);
  void StartPredict(v1::PredictRequest request, CallContext call,
                    internal::Responder<v1::PredictResult> respond);
  void StartGetSession(v1::GetSessionRequest request, CallContext call,
                       internal::Responder<v1::GetSessionResponse> respond);
  void StartEndSession(v1::EndSessionRequest request, CallContext call,
                       internal::Responder<v1::EndSessionResponse> respond);
  void StartFeedback(v1::FeedbackRequest request, CallContext call,
                     internal::Responder<v1::FeedbackResponse> respond);
  /// Runs `work` (a short memory operation) on the blocking pool, never on
  /// gRPC's threads, and answers with its result.
  template <class Reply>
  void RunBlocking(std::function<Result<Reply>()> work, internal::Responder<Reply> respond);
  /// StreamPredict over requests received as bytes: an event that does not
  /// decode is answered in the stream with its error.
  grpc::Status ServeStream(grpc::ServerContext* ctx,
                           grpc::ServerReaderWriter<v1::PredictResult, grpc::ByteBuffer>* stream);
  /// Predict on gRPC's callback API (unary_reactor.h): no thread is held
  /// while a call waits for its message or its answer.
  void ServePredictOnCallbacks();
  CallContext ContextOf(grpc::ServerContextBase* ctx) const;
  /// ContextOf(unary.ctx), cancelled as the call's `gone` flag says.
  CallContext ContextOf(const internal::UnaryCall& unary) const;
  grpc::Status Finish(grpc::ServerContextBase* ctx, std::string_view rpc, const Status& status,
                      Clock::time_point start);
  /// security_->Precheck() (token and role, before a message is read), then
  /// a call slot of the caller into `slot`; a refusal is counted like any
  /// other failed call.
  Status Precheck(grpc::ServerContextBase* ctx, std::string_view rpc, Clock::time_point start,
                  CallSlots::Slot* slot);
  /// security_->Admit(); a refusal is counted like any other failed call.
  /// When admitted and `call` is non-null, the caller is recorded in it.
  /// Returns the refusal as a Status: unary handlers map it, streams answer
  /// the event with it.
  Status Admit(grpc::ServerContextBase* ctx, std::string_view rpc, std::string_view session_id,
               Clock::time_point start, CallContext* call = nullptr);

  PredictionLogic& logic_;
  PredictionMetrics& metrics_;
  std::shared_ptr<const security::ServerSecurity> security_;
  const StreamWriter::Options streams_;
  StreamWatchdog watchdog_;  // cancels the streams whose client stopped reading
  CallSlots call_slots_;
  FirstMessageTimer first_message_;  // cancels unary calls whose message does not come
  internal::BlockingPool blocking_;  // GetSession, EndSession, SubmitFeedback
};

}  // namespace locomem::prediction
