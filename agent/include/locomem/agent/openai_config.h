// The `openai` perception backend's settings (`agent.llm`), beside
// openai_backend.h so that the config reader needs the settings only.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent {

/// Defaults equal docs/METHOD.md's table (gpt-4o, 600 tokens, 0.7 / 0.5).
struct OpenAiConfig {
  std::string base_url = "https://api.openai.com/v1";  ///< env LOCOMEM_LLM_BASE_URL
  std::string model = "gpt-4o";                        ///< env LOCOMEM_LLM_MODEL
  std::string api_key;  ///< env LOCOMEM_LLM_API_KEY, else OPENAI_API_KEY; may stay empty for local servers
  double temperature_perceive = 0.7;
  double temperature_refine = 0.5;
  int max_tokens = 600;
  std::chrono::milliseconds timeout{60000};  ///< per attempt; also capped by the request deadline
  std::chrono::milliseconds connect_timeout{5000};
  int max_attempts = 4;  ///< total HTTP attempts per call (429/5xx/connection errors)
  std::chrono::milliseconds initial_backoff{500};
  std::chrono::milliseconds max_backoff{8000};
  std::chrono::milliseconds max_retry_after{30000};  ///< longer Retry-After: give up at once
  int repair_attempts = 1;                           ///< re-asks when the reply is not a valid record
  std::string image_detail = "auto";                 ///< "auto" | "low" | "high"
  /// "json_schema" (strict) or "json_object" for servers without schema support.
  std::string response_format = "json_schema";
  std::string prompt_version = "v1";  ///< directory under agent/prompts
  /// Extra "Name: value" headers (e.g. "api-key: ..." for Azure).
  std::vector<std::string> extra_headers;
};

/// INVALID_ARGUMENT when a setting is out of range (empty base_url/model,
/// temperature outside [0,2], max_tokens < 1, unknown prompt version, ...).
Status ValidateOpenAiConfig(const OpenAiConfig& cfg);

}  // namespace locomem::agent
