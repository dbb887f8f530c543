// The perception contract every backend (local, openai, cascade) implements.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/agent/event.h"
#include "locomem/memory/decision.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::agent {

using Deadline = std::chrono::steady_clock::time_point;

namespace local {
struct FusionModel;
}  // namespace local

/// What a backend may use besides the event itself.
struct PerceptionContext {
  StmContext stm;  ///< empty in NoMem
  std::optional<Deadline> deadline;
  std::string ns;  ///< LTM namespace of the deployment/request
  /// STM+LTM only: the remembered events whose frames look most like this
  /// event's (retrieved on every event by set similarity of the frame sets,
  /// best first by image_similarity; a read that reinforces nothing). Empty in
  /// NoMem and STMOnly, with an empty memory, or when memory is unreachable.
  std::vector<LtmHit> place_memories;
  /// The event's frame set (DescribeFrameSet), when the pipeline computed
  /// it; empty otherwise (a backend that needs it describes the frames).
  std::vector<float> frame_set;
  /// STM+LTM only: the namespace's fitted fusion model stored in LTM
  /// (locomem/agent/local/fusion_model.h), used by the local backend instead
  /// of its cold default. Null: none stored, or not STM+LTM.
  std::shared_ptr<const local::FusionModel> fusion_model;
};

/// Token accounting of one call (LLM backends; zero for local).
struct Usage {
  std::int64_t prompt_tokens = 0;
  std::int64_t completion_tokens = 0;
  [[nodiscard]] std::int64_t total() const { return prompt_tokens + completion_tokens; }
};

struct PerceptionOutput {
  Perception perception;
  Usage usage;
  /// Name of the backend that produced `perception` when it is not the called
  /// backend's own name() (a FallbackBackend whose fallback answered); empty
  /// = the called backend. The pipeline reports it as PredictionResult.backend.
  std::string answered_by;
  /// Why another backend answered (e.g. "openai failed: UNAVAILABLE: ...;
  /// local answered"); empty when the called backend answered itself.
  std::string fallback_reason;
  /// What each evidence source said and the fused distribution (the local
  /// backend's fusion terms); empty for a backend that names one mode.
  std::vector<memory::SourceDistribution> evidence;
  /// The model behind the answer ("local", an LLM model name) and the fitted
  /// model that calibrated it (the fusion model's id); for decision records.
  std::string model_id;
  std::string calibration_model_id;
};

class PerceptionBackend {
 public:
  virtual ~PerceptionBackend() = default;
  /// "local", "openai", ...
  [[nodiscard]] virtual std::string_view name() const = 0;

  /// Step 1 of docs/METHOD.md. Returns a validated record (see ValidatePerception).
  virtual Result<PerceptionOutput> Perceive(const Event& event, const PerceptionContext& ctx) = 0;

  /// Refinement: STM as it was before this event, the retrieved LTM events,
  /// and the initial perception.
  virtual Result<PerceptionOutput> Refine(const Event& event, const PerceptionContext& ctx,
                                          const std::vector<LtmHit>& ltm, const Perception& initial) = 0;
};

/// INVALID_ARGUMENT (naming the field) when a score is outside [0,1] or NaN,
/// or mode probabilities are malformed. Every backend's output passes here.
Status ValidatePerception(const Perception& p);

}  // namespace locomem::agent
