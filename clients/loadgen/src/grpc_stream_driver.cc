// gRPC streaming driver: `connections` long-lived StreamPredict streams, each
// carrying the events of the sessions assigned to it (one session always on
// the same stream, so its events stay in order). Answers are matched to
// events by event_id. A stream that ends is replaced on the next event.
// Streams have no per-message deadline, so a sweeper thread fails events
// that stay unanswered longer than the deadline (client-side DEADLINE_EXCEEDED).
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "grpc_common.h"

namespace locomem::loadgen {
namespace {

using Clock = std::chrono::steady_clock;
using Done = Driver::Done;
using Completion = std::pair<Done, Outcome>;

void RunAll(std::vector<Completion>& completions) {
  for (auto& [done, outcome] : completions) done(std::move(outcome));
  completions.clear();
}

class Stream final : public grpc::ClientBidiReactor<v1::PredictRequest, v1::PredictResult> {
 public:
  Stream(v1::PredictionService::Stub& stub, std::function<void()> on_late_revision)
      : on_late_revision_(std::move(on_late_revision)) {
    stub.async()->StreamPredict(&context_, this);
    StartRead(&incoming_);
    StartCall();
  }

  /// False when the stream already ended (the caller opens a new one).
  bool Enqueue(v1::PredictRequest request, Done done, Clock::time_point deadline) {
    std::lock_guard lock(mu_);
    if (ended_ || closing_) return false;
    pending_[request.event_id()] = {std::move(done), deadline};
    if (writing_) {
      queue_.push_back(std::move(request));
    } else {
      writing_ = true;
      current_ = std::move(request);
      StartWrite(&current_);
    }
    return true;
  }

  /// Fails events whose deadline has passed.
  void Expire(Clock::time_point now, std::chrono::milliseconds deadline) {
    std::vector<Completion> expired;
    {
      std::lock_guard lock(mu_);
      for (auto it = pending_.begin(); it != pending_.end();) {
        if (it->second.deadline > now) {
          ++it;
          continue;
        }
        Outcome o;
        o.error = "DEADLINE_EXCEEDED";
        o.message = "no answer on the stream within " + std::to_string(deadline.count()) + " ms";
        expired.emplace_back(std::move(it->second.done), std::move(o));
        it = pending_.erase(it);
      }
    }
    RunAll(expired);
  }

  /// Half-closes (after the queued writes); `cancel` aborts instead.
  void Close(bool cancel) {
    std::lock_guard lock(mu_);
    if (cancel) {
      context_.TryCancel();
      return;
    }
    closing_ = true;
    if (!writing_ && !writes_done_) {
      writes_done_ = true;
      StartWritesDone();
    }
  }

  bool WaitFinished(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, timeout, [this] { return finished_; });
  }

  /// True once the stream has ended (OnDone started); it takes no new events.
  bool ended() {
    std::lock_guard lock(mu_);
    return ended_;
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(mu_);
    if (!ok || queue_.empty()) {
      writing_ = false;
      if (ok && closing_ && !writes_done_) {
        writes_done_ = true;
        StartWritesDone();
      }
      return;
    }
    current_ = std::move(queue_.front());
    queue_.pop_front();
    StartWrite(&current_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;  // the stream is ending; OnDone follows
    std::vector<Completion> done;
    bool late = false;
    {
      std::lock_guard lock(mu_);
      const auto it = pending_.find(incoming_.event_id());
      if (it == pending_.end()) {
        late = incoming_.revision() > 0;
      } else if (incoming_.revision() == 0 || incoming_.has_error()) {
        done.emplace_back(std::move(it->second.done), internal::OutcomeOf(incoming_));
        pending_.erase(it);
      }
    }
    if (late && on_late_revision_) on_late_revision_();
    RunAll(done);
    StartRead(&incoming_);
  }

  void OnDone(const grpc::Status& status) override {
    std::vector<Completion> failed;
    {
      std::lock_guard lock(mu_);
      ended_ = true;  // before the callbacks run: they may send the session's next event
      for (auto& [id, p] : pending_) {
        Outcome o = internal::OutcomeOf(status);
        if (o.ok) {
          o.ok = false;
          o.error = "UNFINISHED";
          o.message = "the server closed the stream before answering";
        }
        failed.emplace_back(std::move(p.done), std::move(o));
      }
      pending_.clear();
    }
    RunAll(failed);
    std::lock_guard lock(mu_);
    finished_ = true;
    cv_.notify_all();
  }

 private:
  struct Pending {
    Done done;
    Clock::time_point deadline;
  };

  std::function<void()> on_late_revision_;
  grpc::ClientContext context_;
  v1::PredictResult incoming_;
  std::mutex mu_;
  std::condition_variable cv_;
  v1::PredictRequest current_;
  std::deque<v1::PredictRequest> queue_;
  std::unordered_map<std::string, Pending> pending_;
  bool writing_ = false;
  bool closing_ = false;
  bool writes_done_ = false;
  bool ended_ = false;     // OnDone has started
  bool finished_ = false;  // OnDone has finished; the reactor may be destroyed
};

class StreamDriver final : public Driver {
 public:
  explicit StreamDriver(const DriverOptions& options) : options_(options) {
    const int n = std::max(1, options.connections);
    for (int i = 0; i < n; ++i) {
      channels_.push_back(internal::MakeChannel(options.target, i));
      stubs_.push_back(v1::PredictionService::NewStub(channels_.back()));
    }
    streams_.resize(stubs_.size());
    sweeper_ = std::thread([this] { Sweep(); });
  }
  ~StreamDriver() override { Shutdown(); }

  std::string_view name() const override { return "stream"; }

  Status Connect(std::chrono::milliseconds timeout) override {
    return internal::WaitConnected(channels_, options_.target, timeout);
  }

  void Start(const EventData& event, Done done) override {
    v1::PredictRequest request;
    internal::FillRequest(event, options_, request);
    const std::size_t slot = std::hash<std::string>{}(event.session_id) % streams_.size();
    const auto deadline = Clock::now() + options_.deadline;
    for (int attempt = 0; attempt < 2; ++attempt) {
      Stream* stream = nullptr;
      {
        std::lock_guard lock(mu_);
        if (stopping_) break;
        if (!streams_[slot] || streams_[slot]->ended()) {
          auto fresh = std::make_unique<Stream>(*stubs_[slot], [this] {
            if (late_revision_) late_revision_();
          });
          if (streams_[slot]) ended_.push_back(std::move(streams_[slot]));
          streams_[slot] = std::move(fresh);
        }
        stream = streams_[slot].get();
      }
      // Enqueue keeps `done` only when it accepts the event.
      if (stream->Enqueue(request, done, deadline)) return;
    }
    Outcome o;
    o.error = "CANCELLED";
    o.message = "the stream is closing";
    done(std::move(o));
  }

  void Shutdown() override {
    {
      std::lock_guard lock(mu_);
      if (stopping_) return;
      stopping_ = true;
    }
    sweep_cv_.notify_all();
    if (sweeper_.joinable()) sweeper_.join();
    std::vector<Stream*> all;
    for (auto& s : streams_)
      if (s) all.push_back(s.get());
    for (auto& s : ended_) all.push_back(s.get());
    for (Stream* s : all) s->Close(/*cancel=*/false);
    for (Stream* s : all) {
      if (!s->WaitFinished(std::chrono::seconds(2))) {
        s->Close(/*cancel=*/true);
        s->WaitFinished(std::chrono::hours(1));
      }
    }
  }

 private:
  void Sweep() {
    std::unique_lock lock(mu_);
    while (!stopping_) {
      sweep_cv_.wait_for(lock, std::chrono::milliseconds(50));
      std::vector<Stream*> all;
      for (auto& s : streams_)
        if (s) all.push_back(s.get());
      lock.unlock();
      for (Stream* s : all) s->Expire(Clock::now(), options_.deadline);
      lock.lock();
    }
  }

  DriverOptions options_;
  std::vector<std::shared_ptr<grpc::Channel>> channels_;
  std::vector<std::unique_ptr<v1::PredictionService::Stub>> stubs_;
  std::mutex mu_;
  std::condition_variable sweep_cv_;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::vector<std::unique_ptr<Stream>> ended_;  // kept until shutdown: gRPC may still be in OnDone
  bool stopping_ = false;
  std::thread sweeper_;
};

}  // namespace

std::unique_ptr<Driver> MakeStreamDriver(const DriverOptions& options) {
  return std::make_unique<StreamDriver>(options);
}

}  // namespace locomem::loadgen
