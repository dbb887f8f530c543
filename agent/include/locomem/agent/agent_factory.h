// Construction of the agent's parts from an AgentConfig: the perception
// backends, the safety guard and the cascade. agent::Agent builds a whole
// agent with these; tools and tests that need one part call them directly.
#pragma once

#include <memory>

#include "locomem/agent/agent_config.h"
#include "locomem/agent/backend_kind.h"
#include "locomem/agent/cascade/cascade_coordinator.h"
#include "locomem/agent/fallback_backend.h"
#include "locomem/agent/perception_backend.h"
#include "locomem/agent/safety_guard.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"

namespace locomem::agent {

/// kLocal (the local backend's MakeLocalBackend) or kOpenAi
/// (MakeOpenAiBackend(cfg.llm), wrapped in a FallbackBackend with the local
/// backend when cfg.fallback.enabled; `observer`, borrowed, receives its
/// fallbacks and breaker states). kCascade is not a single backend: it is
/// built with cascade::MakeCascadeCoordinator, and asking for it here is
/// INVALID_ARGUMENT saying so.
Result<std::shared_ptr<PerceptionBackend>> MakePerceptionBackend(BackendKind kind, const AgentConfig& cfg,
                                                                 FallbackObserver* observer = nullptr);
/// The default guard, or the policy file's.
Result<SafetyGuard> MakeSafetyGuard(const AgentConfig& cfg);

namespace cascade {

/// Builds the cascade from an agent config: the local backend
/// (cfg.local) inside a pipeline over `memory` and the embedders with `guard`,
/// and the openai backend (cfg.llm). INVALID_ARGUMENT for an invalid
/// cfg.cascade or cfg.llm.
Result<std::unique_ptr<CascadeCoordinator>> MakeCascadeCoordinator(
    const AgentConfig& cfg, std::shared_ptr<memory::MemoryBackend> memory,
    std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
    SafetyGuard guard, CascadeObserver* observer = nullptr);

}  // namespace cascade
}  // namespace locomem::agent
