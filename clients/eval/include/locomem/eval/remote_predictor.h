// EventPredictor against a running prediction service
// (locomem.v1.PredictionService/Predict over gRPC).
//
// Clean memory per condition: the service's memory cannot be wiped by a
// client, so every condition uses its own session id and its own LTM
// namespace ("eval-<run>-<condition>"), which no other traffic touches; the
// `condition` field selects the ablation. Calibration (--calibrate DIR) is
// done through the public API: before STM+LTM, each labelled event is
// predicted in a calibration session of that namespace and then confirmed
// with SubmitFeedback (the label is stored in LTM as confirmed_mode).
//
// Thread safety: one thread drives it.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "locomem/eval/predictor.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace locomem::eval {

struct RemoteConfig {
  std::string target;   ///< HOST:PORT
  std::string backend;  ///< "" = the service's default
  bool guard_enabled = true;
  std::string calibrate_dir;                   ///< empty = none
  std::string run_id;                          ///< distinguishes this run's sessions/namespaces
  std::string bearer_token;                    ///< sent as "authorization: Bearer ..." when set
  std::chrono::milliseconds deadline{120000};  ///< per call
};

class RemotePredictor final : public EventPredictor {
 public:
  /// Connects (waits up to 10 s for the channel). UNAVAILABLE when the
  /// service cannot be reached.
  static Result<std::unique_ptr<RemotePredictor>> Create(RemoteConfig cfg);

  Status BeginCondition(const std::string& condition) override;
  Status Predict(const DatasetEvent& event, const std::string& grid_jpeg, EvalRecord& record) override;
  Status EndCondition() override;
  [[nodiscard]] std::string Describe() const override;
  [[nodiscard]] int calibration_events() const override { return calibration_events_; }

 private:
  RemotePredictor(RemoteConfig cfg, std::unique_ptr<v1::PredictionService::Stub> stub);
  void Prepare(grpc::ClientContext& ctx) const;
  Result<v1::PredictResult> Call(const v1::PredictRequest& req);
  Status Calibrate();

  RemoteConfig cfg_;
  std::unique_ptr<v1::PredictionService::Stub> stub_;
  v1::Condition condition_ = v1::CONDITION_UNSPECIFIED;
  std::string condition_name_;
  std::string session_id_;
  std::string ns_;
  int calibration_events_ = 0;
};

/// Copies a PredictResult into the prediction fields of a record.
Status FillRecordFromProto(const v1::PredictResult& result, EvalRecord& record);

}  // namespace locomem::eval
