// The outbound side of one StreamPredict: results are handed over without
// blocking and written by the stream's own writer thread.
//
// A worker that finishes an event calls Deliver() and goes on with the next
// event: the result waits in a bounded queue that the writer thread drains
// with the (blocking) sync-API write. A client that stops reading therefore
// stalls only its own writer thread, never a worker. The stream is cancelled
// (once, through `cancel`, with the reason) when
//  * the queue holds `max_queued` results and another one arrives
//    (kQueueFull), or
//  * one write has been blocked for longer than `stall_timeout`
//    (kStalled; found by CheckStall(), which a watchdog calls periodically).
// After a cancellation results are dropped (the events still ran and were
// stored, as for any broken stream).
//
// Cascade results: a provisional result announces its revision; the stream
// stays outstanding until that revision was delivered too, and a revision
// that came before its provisional result is queued right after it.
//
// Lifetime: Added() before an event is handed to the logic; Done() once its
// result was delivered. WaitAll() returns when nothing is outstanding;
// Close() then writes what is queued (unless cancelled) and joins the writer.
//
// Thread safety: every method may be called from any thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <thread>

#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {

/// Why the server cancelled a stream.
enum class StreamCancelReason { kQueueFull, kStalled };
/// "queue_full" or "stalled" (metric label values).
std::string_view StreamCancelReasonName(StreamCancelReason reason);

class StreamWriter {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    std::size_t max_queued = 256;                    ///< results waiting for the writer (>= 1)
    std::chrono::milliseconds stall_timeout{10000};  ///< longest single blocked write
    int max_outstanding = 256;  ///< events admitted and not answered; more are shed (the caller checks)
  };
  /// Writes one result; false once the stream is broken.
  using WriteFn = std::function<bool(const v1::PredictResult&)>;
  /// Cancels the stream; called at most once, on any thread.
  using CancelFn = std::function<void(StreamCancelReason)>;

  StreamWriter(Options options, WriteFn write, CancelFn cancel);
  /// Close().
  ~StreamWriter();
  StreamWriter(const StreamWriter&) = delete;
  StreamWriter& operator=(const StreamWriter&) = delete;

  /// One more event whose result is outstanding.
  void Added();
  /// Queues the result of an event (see the cascade note above). Never blocks
  /// on the client.
  void Deliver(v1::PredictResult result);
  /// Queues the revision of a provisional result.
  void DeliverRevision(v1::PredictResult revision);
  /// The event's result was delivered.
  void Done();
  /// Blocks until no event is outstanding.
  void WaitAll();
  /// Writes what is queued (nothing when cancelled), then stops the writer. Idempotent.
  void Close();

  /// Cancels the stream when a write has been blocked past the stall timeout
  /// at `now`; true if this call cancelled it.
  bool CheckStall(Clock::time_point now);
  [[nodiscard]] bool cancelled() const;
  /// Events added and not done (revisions awaited included).
  [[nodiscard]] int outstanding() const;

 private:
  void WriterLoop();
  // Queues `r` (the lock held); cancels when the queue is full.
  void PushLocked(v1::PredictResult r, std::unique_lock<std::mutex>& lock);
  // Marks the stream cancelled and drops the queue (the lock held); the
  // caller runs cancel_ after unlocking.
  bool CancelLocked();

  const Options options_;
  const WriteFn write_;
  const CancelFn cancel_;

  mutable std::mutex mu_;
  std::condition_variable work_cv_;  // writer: queue not empty or closing
  std::condition_variable idle_cv_;  // WaitAll: outstanding reached 0
  std::deque<v1::PredictResult> queue_;
  int outstanding_ = 0;
  bool closing_ = false;
  bool cancelled_ = false;  // by the server (cancel_ called) or broken (a write failed)
  bool cancel_called_ = false;
  Clock::time_point writing_since_{};                    // start of the write in progress; epoch = none
  std::multiset<std::string> awaited_;                   // provisional queued, revision not yet
  std::multimap<std::string, v1::PredictResult> early_;  // revision before its provisional result
  std::thread writer_;                                   // last: runs WriterLoop over the members above
};

/// Calls CheckStall() of every watched writer every `period` on its own thread.
class StreamWatchdog {
 public:
  explicit StreamWatchdog(std::chrono::milliseconds period);
  /// Stops the thread; every writer must have been forgotten.
  ~StreamWatchdog();
  StreamWatchdog(const StreamWatchdog&) = delete;
  StreamWatchdog& operator=(const StreamWatchdog&) = delete;

  void Watch(StreamWriter* writer);
  /// After this returns the watchdog no longer touches `writer`.
  void Forget(StreamWriter* writer);

 private:
  void Loop();

  const std::chrono::milliseconds period_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::set<StreamWriter*> writers_;
  bool stop_ = false;
  std::thread thread_;  // last
};

}  // namespace locomem::prediction
