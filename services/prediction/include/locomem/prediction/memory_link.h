// The prediction service's view of its memory store, embedded or remote.
//
// MemoryLink wraps the configured MemoryBackend in a decorator that
//  - caps every call with the configured memory timeout (never later than the
//    caller's own deadline, which is propagated unchanged when earlier), and
//  - notices transport failures (UNAVAILABLE, DEADLINE_EXCEEDED from the
//    remote store): the link is then marked unreachable, and a background
//    prober calls Reachable() every `probe_interval` until the store answers
//    again, so memory use resumes by itself, and
//  - turns a remote store's refusal of this service's credentials (wrong or
//    missing memory.remote token/certificate) into UNAVAILABLE naming it, so
//    predictions degrade with that reason instead of failing.
// While the link is unreachable the service answers predictions in NoMem with
// `degraded = true` without calling the store (no per-call timeouts while it
// is down); a call that fails mid-prediction is degraded by the pipeline itself.
//
// Thread safety: every method may be called concurrently. Listeners run on
// the prober thread or on the thread whose call failed.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "locomem/memory/memory_backend.h"

namespace locomem::prediction {

class MemoryLink {
 public:
  struct Options {
    bool remote = false;  ///< false: embedded store, reachable once open
    std::chrono::milliseconds call_timeout{2000};
    std::chrono::milliseconds probe_interval{1000};
  };

  /// `store` must be open (embedded) or constructed (remote; it may be down).
  MemoryLink(std::shared_ptr<memory::MemoryBackend> store, Options options);
  /// Stops the prober.
  ~MemoryLink();
  MemoryLink(const MemoryLink&) = delete;
  MemoryLink& operator=(const MemoryLink&) = delete;

  /// Probes once synchronously, then starts the background prober.
  void Start();

  /// The memory the pipeline uses (the monitored decorator).
  [[nodiscard]] std::shared_ptr<memory::MemoryBackend> memory() const { return monitored_; }

  [[nodiscard]] bool reachable() const { return reachable_.load(); }
  [[nodiscard]] bool remote() const { return options_.remote; }

  /// `listener(reachable)` is called on every change of reachability.
  void AddListener(std::function<void(bool)> listener);

  /// Records a transport failure seen by a call (marks the link unreachable).
  void ReportFailure(const Status& status);
  /// True for the codes that mean "the store did not answer".
  static bool IsTransportFailure(const Status& status);
  /// True for the codes a remote store answers when it refuses this service's
  /// token or certificate (UNAUTHENTICATED, PERMISSION_DENIED). The decorator
  /// turns them into UNAVAILABLE ("memory service refused the credentials:
  /// UNAUTHENTICATED: ...") so the pipeline degrades to NoMem with that reason.
  static bool IsCredentialFailure(const Status& status);

 private:
  class Monitored;
  void SetReachable(bool reachable);
  void ProbeLoop();

  Options options_;
  std::shared_ptr<memory::MemoryBackend> store_;
  std::shared_ptr<memory::MemoryBackend> monitored_;
  std::atomic<bool> reachable_{false};
  std::atomic<bool> credential_warned_{false};  // the refusal is logged once

  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;                                 // guarded by mu_
  std::vector<std::function<void(bool)>> listeners_;  // guarded by mu_
  std::thread prober_;
};

}  // namespace locomem::prediction
