// Construction of the agent's parts from an AgentConfig (agent_factory.h).
#include "locomem/agent/agent_factory.h"

#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/openai_backend.h"

namespace locomem::agent {

Result<std::shared_ptr<PerceptionBackend>> MakePerceptionBackend(BackendKind kind, const AgentConfig& cfg,
                                                                 FallbackObserver* observer) {
  switch (kind) {
    case BackendKind::kLocal:
      return local::MakeLocalBackend(cfg.local);
    case BackendKind::kOpenAi: {
      LOCOMEM_ASSIGN_OR_RETURN(auto llm, MakeOpenAiBackend(cfg.llm));
      if (!cfg.fallback.enabled) return llm;
      // Only the local backend passes ValidateFallbackConfig.
      LOCOMEM_ASSIGN_OR_RETURN(
          auto fb, MakeFallbackBackend(llm, local::MakeLocalBackend(cfg.local), cfg.fallback, observer));
      return std::shared_ptr<PerceptionBackend>(std::move(fb));
    }
    case BackendKind::kCascade:
      break;
  }
  return InvalidArgument(
      "the cascade backend combines local and openai behind a CascadeCoordinator; build it with "
      "cascade::MakeCascadeCoordinator, not as a single perception backend");
}

Result<SafetyGuard> MakeSafetyGuard(const AgentConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(ValidateGuardThresholds(cfg.guard_thresholds).WithContext("guard"));
  GuardPolicy policy = DefaultGuardPolicy();
  if (!cfg.guard_policy_file.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(policy, LoadGuardPolicyFile(cfg.guard_policy_file));
  }
  return SafetyGuard(std::move(policy), cfg.guard_thresholds);
}

namespace cascade {

Result<std::unique_ptr<CascadeCoordinator>> MakeCascadeCoordinator(
    const AgentConfig& cfg, std::shared_ptr<memory::MemoryBackend> memory,
    std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
    SafetyGuard guard, CascadeObserver* observer) {
  LOCOMEM_RETURN_IF_ERROR(ValidateCascadeConfig(cfg.cascade));
  LOCOMEM_ASSIGN_OR_RETURN(auto llm, MakeOpenAiBackend(cfg.llm));
  auto pipeline =
      std::make_shared<Pipeline>(cfg.pipeline, local::MakeLocalBackend(cfg.local), std::move(text_embedder),
                                 std::move(image_embedder), std::move(memory), std::move(guard));
  return std::make_unique<CascadeCoordinator>(cfg.cascade, std::move(pipeline), std::move(llm), observer);
}

}  // namespace cascade
}  // namespace locomem::agent
