// EventPredictor over an agent::Agent in this process, with embedded
// memory: every condition gets a fresh SQLite file under `work_dir`
// (removed when the condition ends) and an agent over it, so each starts
// from a clean memory.
//
// Calibration (--calibrate DIR): before the STM+LTM condition, the labelled
// walk in DIR is imported into the fresh LTM as confirmed events
// (agent::local::ImportLabelledWalk, embedded with the agent's own
// embedders). NoMem and STMOnly never read LTM, so they are not calibrated.
//
// Backend "cascade": each event waits for its LLM revision (up to
// cascade.llm_deadline), so the recorded answer is the final one and memory
// holds it before the next event.
//
// Ownership: owns the memory and the agent.
// Thread safety: one thread drives it (EventPredictor contract).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "locomem/agent/agent.h"
#include "locomem/eval/predictor.h"
#include "locomem/memory/embedded_memory.h"

namespace locomem::eval {

struct InProcessConfig {
  agent::AgentConfig agent;  ///< backend name, pipeline weights, embedders, guard policy
  bool guard_enabled = true;
  std::string calibrate_dir;  ///< empty = no calibration
  /// Calibration also fits and stores the site's fusion model (as `locomem
  /// memory import` does). false: the walk only, as against a service.
  bool fit_site_model = true;
  std::filesystem::path work_dir;  ///< fresh SQLite files go here (must be writable)
};

class InProcessPredictor final : public EventPredictor {
 public:
  /// Checks the config by building an agent once. INVALID_ARGUMENT for an unknown backend.
  static Result<std::unique_ptr<InProcessPredictor>> Create(InProcessConfig cfg);
  ~InProcessPredictor() override;

  Status BeginCondition(const std::string& condition) override;
  Status Predict(const DatasetEvent& event, const std::string& grid_jpeg, EvalRecord& record) override;
  Status EndCondition() override;
  [[nodiscard]] std::string Describe() const override;

  /// Events imported by the last calibration (0 when none ran).
  [[nodiscard]] int calibration_events() const override { return calibration_events_; }
  [[nodiscard]] const agent::SafetyGuard& guard() const { return guard_; }

 private:
  InProcessPredictor(InProcessConfig cfg, agent::SafetyGuard guard);

  InProcessConfig cfg_;
  agent::SafetyGuard guard_;
  std::shared_ptr<memory::EmbeddedMemory> memory_;
  std::unique_ptr<agent::Agent> agent_;  ///< over memory_, for the current condition
  std::filesystem::path db_path_;
  std::string condition_;
  std::string session_id_;
  int calibration_events_ = 0;
};

/// Copies a pipeline result into the prediction fields of a record.
void FillRecord(const agent::PredictionResult& result, EvalRecord& record);
/// FillRecord of the agent's answer, plus the provisional/revision fields when the cascade answered.
void FillAnswerRecord(const agent::AgentAnswer& answer, EvalRecord& record);

}  // namespace locomem::eval
