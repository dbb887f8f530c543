// gRPC unary driver: one asynchronous (callback API) Predict per event,
// sessions spread over `connections` channels by session number.
#include <condition_variable>
#include <mutex>
#include <unordered_set>

#include "grpc_common.h"

namespace locomem::loadgen {
namespace {

class UnaryDriver final : public Driver {
 public:
  explicit UnaryDriver(const DriverOptions& options) : options_(options) {
    const int n = std::max(1, options.connections);
    for (int i = 0; i < n; ++i) {
      channels_.push_back(internal::MakeChannel(options.target, i));
      stubs_.push_back(v1::PredictionService::NewStub(channels_.back()));
    }
  }
  ~UnaryDriver() override { Shutdown(); }

  std::string_view name() const override { return "unary"; }

  Status Connect(std::chrono::milliseconds timeout) override {
    return internal::WaitConnected(channels_, options_.target, timeout);
  }

  void Start(const EventData& event, Done done) override {
    auto* call = new Call;
    call->done = std::move(done);
    internal::FillRequest(event, options_, call->request);
    call->context.set_deadline(std::chrono::system_clock::now() + options_.deadline);
    bool refused = false;
    {
      std::lock_guard lock(mu_);
      refused = shut_down_;
      if (!refused) {
        outstanding_.insert(call);
        ++callbacks_running_;  // decremented at the very end of the callback
      }
    }
    if (refused) {
      Done cb = std::move(call->done);
      delete call;
      Outcome o;
      o.error = "CANCELLED";
      o.message = "the load run is shutting down";
      cb(std::move(o));
      return;
    }
    // Spread sessions over channels; the hash of the session id keeps one
    // session on one channel so its events arrive in order.
    auto& stub = *stubs_[std::hash<std::string>{}(event.session_id) % stubs_.size()];
    stub.async()->Predict(&call->context, &call->request, &call->result, [this, call](grpc::Status status) {
      Outcome o = status.ok() ? internal::OutcomeOf(call->result) : internal::OutcomeOf(status);
      Done cb = std::move(call->done);
      {
        std::lock_guard lock(mu_);
        outstanding_.erase(call);
      }
      delete call;
      cb(std::move(o));
      std::lock_guard lock(mu_);
      --callbacks_running_;
      cv_.notify_all();
    });
  }

  void Shutdown() override {
    std::unique_lock lock(mu_);
    shut_down_ = true;
    for (Call* c : outstanding_) c->context.TryCancel();
    cv_.wait(lock, [this] { return callbacks_running_ <= 0 && outstanding_.empty(); });
  }

 private:
  struct Call {
    grpc::ClientContext context;
    v1::PredictRequest request;
    v1::PredictResult result;
    Done done;
  };

  DriverOptions options_;
  std::vector<std::shared_ptr<grpc::Channel>> channels_;
  std::vector<std::unique_ptr<v1::PredictionService::Stub>> stubs_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::unordered_set<Call*> outstanding_;
  long callbacks_running_ = 0;
  bool shut_down_ = false;
};

}  // namespace

std::unique_ptr<Driver> MakeUnaryDriver(const DriverOptions& options) {
  return std::make_unique<UnaryDriver>(options);
}

}  // namespace locomem::loadgen
