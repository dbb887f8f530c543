// AgentConfig: everything a service needs to build the agent, loaded once
// from YAML (unknown keys rejected), with environment overrides for the LLM
// address and secrets. Defaults equal docs/METHOD.md's table. Declares the
// config and its parsing only; agent_factory.h and agent.h build from it.
// Each part's settings come from that part's own *_config.h, not from the
// part's implementation headers.
#pragma once

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <string_view>

#include "locomem/agent/backend_kind.h"
#include "locomem/agent/cascade/cascade_config.h"
#include "locomem/agent/embedder_config.h"
#include "locomem/agent/fallback_config.h"
#include "locomem/agent/local/local_backend_config.h"
#include "locomem/agent/openai_config.h"
#include "locomem/agent/pipeline.h"      // PipelineConfig
#include "locomem/agent/safety_guard.h"  // GuardThresholds
#include "locomem/agent/speech/speech_config.h"
#include "locomem/config/environment.h"
#include "locomem/config/section.h"

namespace locomem::agent {

struct AgentConfig {
  PipelineConfig pipeline;
  BackendKind backend = BackendKind::kLocal;  ///< `backend` (env LOCOMEM_BACKEND, flag --backend)
  OpenAiConfig llm;
  EmbedderConfig embedder;
  local::LocalBackendConfig local;
  std::string guard_policy_file;     ///< YAML/JSON policy; empty = the default table
  GuardThresholds guard_thresholds;  ///< agent.guard.* judgement thresholds (docs/SAFETY.md)
  cascade::CascadeConfig cascade;    ///< the `cascade` backend (local + llm); see cascade_config.h
  FallbackConfig fallback;           ///< who answers when `openai` fails; see fallback_backend.h
  speech::SpeechConfig speech;       ///< spoken commands (audio in requests); docs/SPEECH.md
};

/// Parses the agent mapping (the value under a service's `agent:` key):
///   condition: stm+ltm          # nomem | stm | stm+ltm
///   namespace: default
///   backend: local              # local | openai | cascade
///   guard: {enabled: true, policy_file: "", window_seconds: 45, uncertain_previous_below: 0.5,
///           clear_max_vagueness: 0.35, clear_max_discrepancy: 0.5, clear_min_confidence: 0.8,
///           replacement_floor: 0.15}
///   clarity: {w_vagueness: 0.3, w_discrepancy: 0.5, w_confidence: 0.2}
///   threshold: {base: 0.35, step: 0.01, max: 0.75}
///   ltm_top_k: 5
///   llm: {base_url, model, api_key, temperature_perceive, temperature_refine, max_tokens,
///         timeout_ms, connect_timeout_ms, max_attempts, initial_backoff_ms, max_backoff_ms,
///         max_retry_after_ms, repair_attempts, image_detail, response_format, prompt_version}
///   embedder: {text: hashed, image: descriptor, text_dim: 768, image_dim: 768,
///              openai: {base_url, model, api_key, timeout_ms, max_attempts}}
///   local: {command_weight, vagueness_discount, visual_weight, stm_weight, ltm_weight, ltm_place_weight,
///           ltm_labelled_vote, ltm_unlabelled_vote, ltm_min_similarity, ltm_text_floor,
///           ltm_image_floor, temperature, source_floor, analysis_side, use_visual,
///           rules: {NAME: bool}}   # cue/rule off switches, LocalRuleSwitches()
///   cascade: {policy, local_deadline_ms, llm_deadline_ms, commit, max_revision_age_ms,
///             max_concurrent_llm, max_queue, daily_token_budget, circuit_failures, circuit_open_ms}
///   fallback: {enabled: true, backend: local, circuit_failures: 3, circuit_open_ms: 30000,
///              reserve_ms: 500}
///       # backend openai only: when the LLM fails after its retries, is skipped by the open
///       # circuit breaker, or would leave less than reserve_ms before the deadline, the
///       # fallback answers (PredictionResult.backend / fallback_reason say who and why)
/// An absent section gives the defaults. INVALID_ARGUMENT in the config
/// format (config/section.h) naming the dotted key.
Status ParseAgentSection(const config::Section& section, AgentConfig* cfg);
/// The same for a standalone agent mapping (keys without an `agent.` prefix).
Result<AgentConfig> AgentConfigFromYaml(const YAML::Node& node);
/// Same from YAML text.
Result<AgentConfig> ParseAgentConfig(std::string_view yaml);
/// The environment overrides, applied by a binary's entry point:
///   LOCOMEM_BACKEND -> backend;
///   LOCOMEM_LLM_BASE_URL, LOCOMEM_LLM_MODEL, LOCOMEM_LLM_API_KEY -> llm.*;
///   LOCOMEM_EMBED_BASE_URL (else LOCOMEM_LLM_BASE_URL), LOCOMEM_EMBED_MODEL,
///   LOCOMEM_LLM_API_KEY -> embedder.openai.*;
///   LOCOMEM_ASR_BASE_URL, LOCOMEM_ASR_MODEL, LOCOMEM_ASR_API_KEY -> speech.openai.*;
///   OPENAI_API_KEY -> each api_key still empty.
/// Empty variables are ignored. INVALID_ARGUMENT naming the variable when
/// LOCOMEM_BACKEND is not a backend name (BackendKindNames()).
Status ApplyEnvOverrides(AgentConfig& cfg, const config::Environment& env);

}  // namespace locomem::agent
