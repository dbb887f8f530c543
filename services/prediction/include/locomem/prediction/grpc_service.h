// gRPC adapter: locomem.v1.PredictionService on top of PredictionLogic.
//
// Unary calls block their gRPC thread until the logic answers. StreamPredict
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

#include "locomem/prediction/call_guard.h"
#include "locomem/prediction/prediction_logic.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/prediction/stream_writer.h"
#include "locomem/security/server_security.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace locomem::prediction {

/// Bounds on the calls one principal holds open (call_guard.h).
struct CallLimits {
  std::size_t max_calls_per_principal = 192;               ///< 0 = no cap
  std::chrono::milliseconds first_message_timeout{10000};  ///< unary calls; 0 = none
};

class PredictionGrpcService final : public v1::PredictionService::Service {
 public:
  /// Every handler first passes the call through `security`->Admit() (token,
  /// role, session patterns, rate limits; StreamPredict: per event) and reads
  /// or stores nothing when refused. `security` must outlive the service.
  PredictionGrpcService(PredictionLogic& logic, PredictionMetrics& metrics,
                        std::shared_ptr<const security::ServerSecurity> security,
                        StreamWriter::Options streams = {}, CallLimits calls = {});

  grpc::Status Predict(grpc::ServerContext* ctx, const v1::PredictRequest* request,
                       v1::PredictResult* reply) override;
  grpc::Status GetSession(grpc::ServerContext* ctx, const v1::GetSessionRequest* request,
                          v1::GetSessionResponse* reply) override;
  grpc::Status EndSession(grpc::ServerContext* ctx, const v1::EndSessionRequest* request,
                          v1::EndSessionResponse* reply) override;
  grpc::Status SubmitFeedback(grpc::ServerContext* ctx, const v1::FeedbackRequest* request,
                              v1::FeedbackResponse* reply) override;

 private:
  /// Replaces the generated handler of unary `rpc` by one that reads the
  /// request as bytes, decodes it (a failure is the call's status) and then
  /// calls `handler` as the generated one would.
  /// `Request` may be const (the generated signatures) or not (a handler
  /// that takes the decoded request over instead of copying it).
  template <class Request, class Reply>
  void DecodeRequestsHere(std::string_view rpc,
                          grpc::Status (PredictionGrpcService::*handler)(grpc::ServerContext*, Request*,
                                                                         Reply*));
  /// Predict on a decoded request it may move from (the grid is not copied).
  grpc::Status PredictOwned(grpc::ServerContext* ctx, v1::PredictRequest* request, v1::PredictResult* reply);
  /// StreamPredict over requests received as bytes: an event that does not
  /// decode is answered in the stream with its error.
  grpc::Status ServeStream(grpc::ServerContext* ctx,
                           grpc::ServerReaderWriter<v1::PredictResult, grpc::ByteBuffer>* stream);
  CallContext ContextOf(grpc::ServerContext* ctx) const;
  grpc::Status Finish(grpc::ServerContext* ctx, std::string_view rpc, const Status& status,
                      Clock::time_point start);
  /// security_->Precheck() (token and role, before a message is read), then
  /// a call slot of the caller into `slot`; a refusal is counted like any
  /// other failed call.
  grpc::Status Precheck(grpc::ServerContext* ctx, std::string_view rpc, Clock::time_point start,
                        CallSlots::Slot* slot);
  /// security_->Admit(); a refusal is counted like any other failed call.
  /// When admitted and `call` is non-null, the caller is recorded in it.
  /// Returns the refusal as a Status: unary handlers map it, streams answer
  /// the event with it.
  Status Admit(grpc::ServerContext* ctx, std::string_view rpc, std::string_view session_id,
               Clock::time_point start, CallContext* call = nullptr);

  PredictionLogic& logic_;
  PredictionMetrics& metrics_;
  std::shared_ptr<const security::ServerSecurity> security_;
  const StreamWriter::Options streams_;
  StreamWatchdog watchdog_;  // cancels the streams whose client stopped reading
  CallSlots call_slots_;
  FirstMessageTimer first_message_;  // cancels unary calls whose message does not come
};

}  // namespace locomem::prediction
