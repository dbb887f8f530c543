#include "locomem/prediction/stream_writer.h"

#include <algorithm>

namespace locomem::prediction {

std::string_view StreamCancelReasonName(StreamCancelReason reason) {
  switch (reason) {
    case StreamCancelReason::kQueueFull:
      return "queue_full";
    case StreamCancelReason::kStalled:
      return "stalled";
  }
  return "unknown";
}

StreamWriter::StreamWriter(Options options, WriteFn write, CancelFn cancel)
    : options_{std::max<std::size_t>(1, options.max_queued), options.stall_timeout, options.max_outstanding},
      write_(std::move(write)),
      cancel_(std::move(cancel)),
      writer_([this] { WriterLoop(); }) {}

StreamWriter::~StreamWriter() {
  Close();
}

void StreamWriter::Added() {
  std::lock_guard lock(mu_);
  ++outstanding_;
}

void StreamWriter::Deliver(v1::PredictResult result) {
  std::unique_lock lock(mu_);
  const bool provisional = result.provisional();
  const std::string event_id = provisional ? result.event_id() : std::string();
  PushLocked(std::move(result), lock);
  if (!provisional) return;
  const auto early = early_.find(event_id);
  if (early != early_.end()) {
    v1::PredictResult revision = std::move(early->second);
    early_.erase(early);
    PushLocked(std::move(revision), lock);
  } else {
    awaited_.insert(event_id);
    ++outstanding_;
  }
}

void StreamWriter::DeliverRevision(v1::PredictResult revision) {
  std::unique_lock lock(mu_);
  const auto it = awaited_.find(revision.event_id());
  if (it == awaited_.end()) {
    early_.emplace(revision.event_id(), std::move(revision));
    return;
  }
  awaited_.erase(it);
  PushLocked(std::move(revision), lock);
  if (--outstanding_ == 0) idle_cv_.notify_all();
}

void StreamWriter::Done() {
  std::lock_guard lock(mu_);
  if (--outstanding_ == 0) idle_cv_.notify_all();
}

void StreamWriter::WaitAll() {
  std::unique_lock lock(mu_);
  idle_cv_.wait(lock, [&] { return outstanding_ == 0; });
}

void StreamWriter::Close() {
  {
    std::lock_guard lock(mu_);
    closing_ = true;
  }
  work_cv_.notify_all();
  if (writer_.joinable() && writer_.get_id() != std::this_thread::get_id()) writer_.join();
}

bool StreamWriter::CheckStall(Clock::time_point now) {
  bool call = false;
  {
    std::lock_guard lock(mu_);
    if (cancelled_ || writing_since_ == Clock::time_point{} || now - writing_since_ <= options_.stall_timeout)
      return false;
    call = CancelLocked();
  }
  if (call) cancel_(StreamCancelReason::kStalled);
  return call;
}

int StreamWriter::outstanding() const {
  std::lock_guard lock(mu_);
  return outstanding_;
}

bool StreamWriter::cancelled() const {
  std::lock_guard lock(mu_);
  return cancelled_;
}

void StreamWriter::PushLocked(v1::PredictResult r, std::unique_lock<std::mutex>& lock) {
  if (cancelled_) return;
  if (queue_.size() >= options_.max_queued) {
    if (CancelLocked()) {
      lock.unlock();
      cancel_(StreamCancelReason::kQueueFull);
      lock.lock();
    }
    return;
  }
  queue_.push_back(std::move(r));
  work_cv_.notify_one();
}

bool StreamWriter::CancelLocked() {
  cancelled_ = true;
  queue_.clear();
  if (cancel_called_) return false;
  cancel_called_ = true;
  return true;
}

void StreamWriter::WriterLoop() {
  std::unique_lock lock(mu_);
  while (true) {
    work_cv_.wait(lock, [&] { return closing_ || !queue_.empty(); });
    if (queue_.empty()) return;  // closing and everything written (or dropped)
    v1::PredictResult r = std::move(queue_.front());
    queue_.pop_front();
    writing_since_ = Clock::now();
    lock.unlock();
    const bool written = write_(r);
    lock.lock();
    writing_since_ = Clock::time_point{};
    if (!written) {
      // The client went away (or the stream was cancelled): nothing more can be sent.
      cancelled_ = true;
      queue_.clear();
    }
  }
}

StreamWatchdog::StreamWatchdog(std::chrono::milliseconds period)
    : period_(std::max(std::chrono::milliseconds(1), period)), thread_([this] { Loop(); }) {}

StreamWatchdog::~StreamWatchdog() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void StreamWatchdog::Watch(StreamWriter* writer) {
  std::lock_guard lock(mu_);
  writers_.insert(writer);
}

void StreamWatchdog::Forget(StreamWriter* writer) {
  std::lock_guard lock(mu_);
  writers_.erase(writer);
}

void StreamWatchdog::Loop() {
  std::unique_lock lock(mu_);
  while (!cv_.wait_for(lock, period_, [&] { return stop_; })) {
    // Under the lock: Forget() waits, so a writer is not destroyed while checked.
    const auto now = StreamWriter::Clock::now();
    for (StreamWriter* w : writers_) w->CheckStall(now);
  }
}

}  // namespace locomem::prediction
