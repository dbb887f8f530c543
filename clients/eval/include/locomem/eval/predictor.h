// What the runner drives: something that predicts the events of one worker
// session under one condition. Two implementations: InProcessPredictor
// (agent::Pipeline over embedded memory) and RemotePredictor (a running
// prediction service over gRPC).
//
// Thread safety: one predictor is driven by one thread.
#pragma once

#include <string>

#include "locomem/eval/dataset.h"
#include "locomem/eval/record.h"
#include "locomem/status.h"

namespace locomem::eval {

class EventPredictor {
 public:
  virtual ~EventPredictor() = default;
  /// Starts `condition` ("nomem", "stm", "stm+ltm") from a clean memory:
  /// new session, empty STM and LTM (plus the calibration events, if any).
  virtual Status BeginCondition(const std::string& condition) = 0;
  /// Predicts `event` (capture time = event.start) and fills the prediction
  /// fields of `record` (predicted/initial mode, scores, refined, guard,
  /// backend, stage timings). The caller fills the ground truth and latency.
  virtual Status Predict(const DatasetEvent& event, const std::string& grid_jpeg, EvalRecord& record) = 0;
  /// Ends the condition's session and releases its memory.
  virtual Status EndCondition() = 0;
  /// Human-readable description for the run metadata ("in-process local").
  [[nodiscard]] virtual std::string Describe() const = 0;
  /// Calibration events stored in LTM by the last BeginCondition (0 when
  /// none: no calibration configured, or a condition that does not read LTM).
  [[nodiscard]] virtual int calibration_events() const { return 0; }
};

}  // namespace locomem::eval
