// A unary call served on gRPC's callback API, so that no thread is
// held while the call waits for its message or for its answer.
//
// The method is registered as a stream (the wire stays unary for clients), so
// the reactor exists as soon as the call's headers arrive:
//   1. `precheck` runs on them (token, role, call slot). A refusal finishes
//      the call at once: a caller without a token costs no thread and no
//      read, however many such calls it opens.
//   2. The one message is read as bytes, within the first-message timeout.
//   3. `on_message` gets the bytes and a Responder. It may answer at once or
//      later from any thread (a worker, when the prediction is done).
// The Responder answers once: the first of the handler's answer, the client's
// cancellation and a missing message wins, and a later answer is dropped
// (the call, and its context, may be gone by then).
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/server_callback.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <utility>

#include "locomem/prediction/call_guard.h"
#include "locomem/status.h"

namespace locomem::prediction::internal {

/// What a unary reactor's call knows of itself once the message is read.
struct UnaryCall {
  grpc::ServerContextBase* ctx = nullptr;  ///< valid until the Responder has answered
  /// True once the client went away (cancelled, deadline) or the call was
  /// answered; safe to read from any thread at any time.
  std::shared_ptr<const std::atomic<bool>> gone;
};

/// Answers a unary call once; copyable, callable from any thread.
template <class Reply>
class Responder {
 public:
  /// `finish` maps the outcome to the call's status (metrics, trailers); it
  /// runs only when this answer is the call's, with the call still alive.
  using Finish = std::function<grpc::Status(grpc::ServerContextBase*, const Status&)>;
  struct Shared;

  explicit Responder(std::shared_ptr<Shared> shared) : shared_(std::move(shared)) {}
  /// Sends `reply` when `status` is OK, the status otherwise.
  void operator()(const Status& status, Reply reply = {}) const { shared_->Answer(status, std::move(reply)); }
  /// Sends the result's value, or its error.
  void Answer(Result<Reply> result) const {
    if (result.ok())
      (*this)(Status::Ok(), std::move(result).value());
    else
      (*this)(result.status());
  }

 private:
  std::shared_ptr<Shared> shared_;
};

template <class Reply>
class UnaryReactor;

template <class Reply>
struct Responder<Reply>::Shared {
  std::mutex mu;
  UnaryReactor<Reply>* reactor = nullptr;  // null once the call is done; guarded by mu
  bool answered = false;                   // guarded by mu
  std::shared_ptr<std::atomic<bool>> gone = std::make_shared<std::atomic<bool>>(false);
  Finish finish;

  void Answer(const Status& status, Reply reply) {
    UnaryReactor<Reply>* to = nullptr;
    {
      std::lock_guard lock(mu);
      if (answered || reactor == nullptr) return;
      answered = true;
      to = reactor;
    }
    gone->store(true);
    // Outside the lock: gRPC may run OnDone inline in Finish. The reactor
    // lives until then, since only this (first) answer finishes the call.
    to->Send(finish(to->context(), status), std::move(reply));
  }
};

template <class Reply>
class UnaryReactor final : public grpc::ServerBidiReactor<grpc::ByteBuffer, Reply> {
 public:
  using Precheck = std::function<Status(grpc::ServerContextBase*, CallSlots::Slot*)>;
  using OnMessage = std::function<void(grpc::ByteBuffer&, const UnaryCall&, Responder<Reply>)>;

  /// Starts serving the call; the reactor deletes itself when the call is done.
  UnaryReactor(grpc::CallbackServerContext* ctx, FirstMessageTimer& first_message, const Precheck& precheck,
               typename Responder<Reply>::Finish finish, OnMessage on_message)
      : ctx_(ctx), first_message_(first_message), on_message_(std::move(on_message)) {
    shared_ = std::make_shared<typename Responder<Reply>::Shared>();
    shared_->reactor = this;
    shared_->finish = std::move(finish);
    if (const Status checked = precheck(ctx, &slot_); !checked.ok()) {
      Responder<Reply>{shared_}(checked);
      return;
    }
    timer_ = first_message_.Arm(ctx);
    reading_ = true;
    this->StartRead(&bytes_);
  }

  grpc::ServerContextBase* context() const { return ctx_; }

  /// Called by Shared::Answer, once.
  void Send(const grpc::Status& status, Reply reply) {
    if (!status.ok()) {
      this->Finish(status);
      return;
    }
    reply_ = std::move(reply);
    this->StartWriteAndFinish(&reply_, grpc::WriteOptions(), status);
  }

  void OnReadDone(bool ok) override {
    const bool timed_out = first_message_.Disarm(timer_);
    {
      std::lock_guard lock(shared_->mu);
      reading_ = false;
    }
    Responder<Reply> respond(shared_);
    if (timed_out) {
      respond(RequestTimeout("the request message did not arrive within " +
                             std::to_string(first_message_.timeout().count()) +
                             " ms of its headers (server.grpc_first_message_timeout_ms)"));
      return;
    }
    if (!ok) {
      respond(Cancelled("the request never arrived"));
      return;
    }
    on_message_(bytes_, UnaryCall{ctx_, shared_->gone}, respond);
  }

  void OnCancel() override {
    shared_->gone->store(true);
    {
      // A pending read completes (not ok) and answers; otherwise answer now.
      std::lock_guard lock(shared_->mu);
      if (reading_) return;
    }
    Responder<Reply>{shared_}(Cancelled("the caller cancelled the request"));
  }

  void OnDone() override {
    {
      std::lock_guard lock(shared_->mu);
      shared_->reactor = nullptr;
    }
    delete this;
  }

 private:
  grpc::CallbackServerContext* ctx_;
  FirstMessageTimer& first_message_;
  OnMessage on_message_;
  std::shared_ptr<typename Responder<Reply>::Shared> shared_;
  CallSlots::Slot slot_;  // held while the call lasts
  std::uint64_t timer_ = 0;
  bool reading_ = false;  // guarded by shared_->mu
  grpc::ByteBuffer bytes_;
  Reply reply_;
};

}  // namespace locomem::prediction::internal
