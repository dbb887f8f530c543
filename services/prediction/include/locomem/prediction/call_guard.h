// Bounds on the gRPC calls a principal holds open: each call being handled
// holds a server thread (the gRPC thread quota caps them all), so without a
// share per principal one token holder could take every thread by opening
// calls and never sending their message.
//
//  * CallSlots: at most `max_per_principal` calls of one principal are
//    handled at once; one more is refused with RESOURCE_EXHAUSTED.
//  * FirstMessageTimer: a unary call whose request message has not arrived
//    within the timeout is cancelled, which frees its thread.
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "locomem/status.h"

namespace grpc {
class ServerContextBase;
}

namespace locomem::prediction {

class CallSlots {
 public:
  /// `max_per_principal` 0 = no cap.
  explicit CallSlots(std::size_t max_per_principal) : max_(max_per_principal) {}

  /// A call slot; released on destruction.
  class Slot {
   public:
    Slot() = default;
    ~Slot() { Release(); }
    Slot(Slot&& other) noexcept : owner_(other.owner_), principal_(std::move(other.principal_)) {
      other.owner_ = nullptr;
    }
    Slot& operator=(Slot&& other) noexcept {
      if (this != &other) {
        Release();
        owner_ = other.owner_;
        principal_ = std::move(other.principal_);
        other.owner_ = nullptr;
      }
      return *this;
    }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;

   private:
    friend class CallSlots;
    Slot(CallSlots* owner, std::string principal) : owner_(owner), principal_(std::move(principal)) {}
    void Release();
    CallSlots* owner_ = nullptr;
    std::string principal_;
  };

  /// Takes a slot for one call of `principal`; RESOURCE_EXHAUSTED naming the
  /// cap when the principal already holds `max_per_principal`.
  Result<Slot> Take(const std::string& principal);
  /// Calls of `principal` being handled now.
  [[nodiscard]] std::size_t held(const std::string& principal) const;

 private:
  const std::size_t max_;
  mutable std::mutex mu_;
  std::map<std::string, std::size_t, std::less<>> held_;  // guarded by mu_
};

class FirstMessageTimer {
 public:
  using Clock = std::chrono::steady_clock;
  /// `timeout` 0 = calls are never cancelled.
  explicit FirstMessageTimer(std::chrono::milliseconds timeout);
  /// Stops the thread; every armed call must have been disarmed.
  ~FirstMessageTimer();
  FirstMessageTimer(const FirstMessageTimer&) = delete;
  FirstMessageTimer& operator=(const FirstMessageTimer&) = delete;

  /// Cancels `ctx` (TryCancel) unless Disarm is called with the returned
  /// ticket within the timeout.
  std::uint64_t Arm(grpc::ServerContextBase* ctx);
  /// After this returns the timer no longer touches the call; true when it
  /// had already cancelled it.
  bool Disarm(std::uint64_t ticket);
  [[nodiscard]] std::chrono::milliseconds timeout() const { return timeout_; }

 private:
  void Loop();

  const std::chrono::milliseconds timeout_;
  std::mutex mu_;
  std::condition_variable cv_;
  struct Armed {
    grpc::ServerContextBase* ctx = nullptr;
    Clock::time_point due;
  };
  std::map<std::uint64_t, Armed> armed_;  // by ticket (= arming order, so due times ascend); guarded by mu_
  std::uint64_t next_ticket_ = 1;         // guarded by mu_; 0 = "not armed"
  bool stop_ = false;                     // guarded by mu_
  std::thread thread_;
};

}  // namespace locomem::prediction
