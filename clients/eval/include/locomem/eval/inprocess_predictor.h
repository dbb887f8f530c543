// EventPredictor over the agent's Pipeline in this process, with embedded
// memory: every condition gets a fresh SQLite file under `work_dir`
// (removed when the condition ends), so each starts from a clean memory.
//
// Calibration (--calibrate DIR): before the STM+LTM condition, the labelled
// walk in DIR is imported into the fresh LTM as confirmed events
// (agent::local::ImportLabelledWalk, embedded with the pipeline's own
// embedders). NoMem and STMOnly never read LTM, so they are not calibrated.
//
// Ownership: owns the backend, embedders, memory and pipeline.
// Thread safety: one thread drives it (EventPredictor contract).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "locomem/agent/agent_config.h"
#include "locomem/agent/cascade/cascade_coordinator.h"
#include "locomem/agent/pipeline.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/eval/predictor.h"
#include "locomem/memory/embedded_memory.h"

namespace locomem::eval {

struct InProcessConfig {
  agent::AgentConfig agent;  ///< backend name, pipeline weights, embedders, guard policy
  bool guard_enabled = true;
  std::string calibrate_dir;       ///< empty = no calibration
  std::filesystem::path work_dir;  ///< fresh SQLite files go here (must be writable)
};

class InProcessPredictor final : public EventPredictor {
 public:
  /// Builds backend and embedders. INVALID_ARGUMENT for an unknown backend.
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
  InProcessPredictor(InProcessConfig cfg, std::shared_ptr<agent::PerceptionBackend> backend,
                     std::shared_ptr<agent::TextEmbedder> text, std::shared_ptr<agent::ImageEmbedder> image,
                     agent::SafetyGuard guard);

  InProcessConfig cfg_;
  std::shared_ptr<agent::PerceptionBackend> backend_;
  /// Events with audio (AttachAudio); loads its models on the first one.
  std::shared_ptr<agent::speech::SpeechRecognizer> recognizer_;
  std::shared_ptr<agent::TextEmbedder> text_;
  std::shared_ptr<agent::ImageEmbedder> image_;
  agent::SafetyGuard guard_;
  std::shared_ptr<memory::EmbeddedMemory> memory_;
  std::unique_ptr<agent::Pipeline> pipeline_;
  /// Backend "cascade": replaces pipeline_. Each event waits for its LLM
  /// revision (up to cascade.llm_deadline), so the recorded answer is the
  /// final one and memory holds it before the next event.
  std::unique_ptr<agent::cascade::CascadeCoordinator> cascade_;
  std::filesystem::path db_path_;
  std::string condition_;
  std::string session_id_;
  int calibration_events_ = 0;
};

/// Copies a pipeline result into the prediction fields of a record.
void FillRecord(const agent::PredictionResult& result, EvalRecord& record);
/// FillRecord of the cascade's answer plus the provisional/revision fields.
void FillCascadeRecord(const agent::cascade::UnaryAnswer& answer, EvalRecord& record);

}  // namespace locomem::eval
