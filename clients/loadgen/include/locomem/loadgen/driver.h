// Transports that carry the load: gRPC unary Predict, gRPC StreamPredict,
// and REST POST /v1/predict. The runner decides WHEN an event is sent; a
// driver only sends it and reports how it ended.
//
// Contract: Start() never blocks on the network (it queues or starts an
// asynchronous call) and calls `done` exactly once per event, on any
// thread, possibly before Start returns. Shutdown() ends whatever is still
// outstanding (each gets `done` with CANCELLED) and returns once no callback
// is running or pending; the driver may then be destroyed.
//
// Thread safety: Start may be called concurrently from several threads,
// including from inside a `done` callback.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "locomem/condition.h"
#include "locomem/loadgen/frame_source.h"
#include "locomem/loadgen/report.h"
#include "locomem/loadgen/target.h"
#include "locomem/status.h"

namespace locomem::loadgen {

/// One event, fully determined by its slot (see EventFor in runner.h).
struct EventData {
  std::string session_id;
  std::string event_id;
  double timestamp = 0.0;           ///< capture time, strictly increasing per session
  const FrameItem* item = nullptr;  ///< borrowed; lives as long as the run
};

struct DriverOptions {
  Target target;
  int connections = 4;  ///< gRPC channels, gRPC streams, or HTTP keep-alive connections
  std::chrono::milliseconds deadline{5000};
  std::string ns;                      ///< LTM namespace sent with every event ("" = server default)
  std::string backend;                 ///< perception backend ("" = server default)
  std::optional<Condition> condition;  ///< nullopt = server default
};

class Driver {
 public:
  using Done = std::function<void(Outcome)>;
  virtual ~Driver() = default;
  /// "unary", "stream" or "rest".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Waits until the server accepts connections; UNAVAILABLE after `timeout`.
  virtual Status Connect(std::chrono::milliseconds timeout) = 0;
  virtual void Start(const EventData& event, Done done) = 0;
  /// Called for every revision (revision > 0) that arrives after an event's first answer.
  virtual void SetLateRevisionHandler(std::function<void()> handler) { late_revision_ = std::move(handler); }
  virtual void Shutdown() = 0;

 protected:
  std::function<void()> late_revision_;
};

std::unique_ptr<Driver> MakeUnaryDriver(const DriverOptions& options);
std::unique_ptr<Driver> MakeStreamDriver(const DriverOptions& options);
std::unique_ptr<Driver> MakeRestDriver(const DriverOptions& options);

}  // namespace locomem::loadgen
