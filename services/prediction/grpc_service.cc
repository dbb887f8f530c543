#include "grpc_service.h"

#include <spdlog/spdlog.h>

#include <condition_variable>
#include <mutex>

#include "locomem/service/status_mapping.h"

namespace locomem::prediction {
namespace {

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Waits for the stream's outstanding events and serialises writes: the sync
// API allows one Write at a time.
class StreamState {
 public:
  void Added() {
    std::lock_guard lock(mu_);
    ++outstanding_;
  }
  // Returns false once the stream is broken (the result could not be sent).
  bool Write(grpc::ServerReaderWriter<v1::PredictResult, v1::PredictRequest>* stream,
             const v1::PredictResult& r) {
    std::lock_guard lock(mu_);
    if (broken_) return false;
    if (!stream->Write(r)) broken_ = true;
    return !broken_;
  }
  void Done() {
    std::lock_guard lock(mu_);
    if (--outstanding_ == 0) cv_.notify_all();
  }
  void WaitAll() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return outstanding_ == 0; });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int outstanding_ = 0;
  bool broken_ = false;
};

v1::PredictResult ErrorResult(const v1::PredictRequest& req, const Status& s) {
  v1::PredictResult r;
  r.set_event_id(req.event_id());
  r.set_session_id(req.session_id());
  r.set_timestamp(req.timestamp());
  auto* e = r.mutable_error();
  e->set_code(static_cast<int>(s.code()));
  e->set_status(std::string(StatusCodeName(s.code())));
  e->set_message(s.message());
  return r;
}

}  // namespace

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

grpc::Status PredictionGrpcService::Finish(std::string_view rpc, const Status& status,
                                           Clock::time_point start) {
  metrics_.ObserveGrpc(rpc, status.code(), SecondsSince(start));
  if (!status.ok()) metrics_.CountError("grpc", status.code());
  return service::ToGrpcStatus(status);
}

grpc::Status PredictionGrpcService::Predict(grpc::ServerContext* ctx, const v1::PredictRequest* request,
                                            v1::PredictResult* reply) {
  const auto start = Clock::now();
  auto result = logic_.Predict(*request, ContextOf(ctx));
  if (result.ok()) *reply = std::move(result).value();
  return Finish("Predict", result.status(), start);
}

grpc::Status PredictionGrpcService::StreamPredict(
    grpc::ServerContext* ctx, grpc::ServerReaderWriter<v1::PredictResult, v1::PredictRequest>* stream) {
  metrics_.StreamOpened();
  StreamState state;
  v1::PredictRequest request;
  std::uint64_t events = 0;
  while (stream->Read(&request)) {
    ++events;
    const auto start = Clock::now();
    // A stream has no per-event deadline; the logic's default timeout bounds each event.
    CallContext c;
    c.transport = "grpc-stream";
    c.cancelled = [ctx] { return ctx->IsCancelled(); };
    state.Added();
    const Status queued =
        logic_.PredictAsync(request, c, [this, &state, stream, request, start](Result<v1::PredictResult> r) {
          const Status s = r.status();
          metrics_.ObserveGrpc("StreamPredict", s.code(), SecondsSince(start));
          if (!s.ok()) metrics_.CountError("grpc", s.code());
          state.Write(stream, r.ok() ? r.value() : ErrorResult(request, s));
          state.Done();
        });
    if (!queued.ok()) {
      metrics_.ObserveGrpc("StreamPredict", queued.code(), SecondsSince(start));
      metrics_.CountError("grpc", queued.code());
      state.Write(stream, ErrorResult(request, queued));
      state.Done();
    }
  }
  // The references captured by queued events must stay valid until they ran.
  state.WaitAll();
  metrics_.StreamClosed();
  spdlog::debug("stream closed after {} events (cancelled={})", events, ctx->IsCancelled());
  return grpc::Status::OK;
}

grpc::Status PredictionGrpcService::GetSession(grpc::ServerContext* ctx, const v1::GetSessionRequest* request,
                                               v1::GetSessionResponse* reply) {
  const auto start = Clock::now();
  auto r = logic_.GetSession(*request, ContextOf(ctx));
  if (r.ok()) *reply = std::move(r).value();
  return Finish("GetSession", r.status(), start);
}

grpc::Status PredictionGrpcService::EndSession(grpc::ServerContext* ctx, const v1::EndSessionRequest* request,
                                               v1::EndSessionResponse* reply) {
  const auto start = Clock::now();
  auto r = logic_.EndSession(*request, ContextOf(ctx));
  if (r.ok()) *reply = std::move(r).value();
  return Finish("EndSession", r.status(), start);
}

grpc::Status PredictionGrpcService::SubmitFeedback(grpc::ServerContext* ctx,
                                                   const v1::FeedbackRequest* request,
                                                   v1::FeedbackResponse* reply) {
  const auto start = Clock::now();
  auto r = logic_.SubmitFeedback(*request, ContextOf(ctx));
  if (r.ok()) *reply = std::move(r).value();
  return Finish("SubmitFeedback", r.status(), start);
}

}  // namespace locomem::prediction
