// The `openai` perception backend: any OpenAI-compatible chat-completions
// server (OpenAI, Azure OpenAI, vLLM, Ollama, llama.cpp server).
//
// Each call sends the versioned system + user prompt (agent/prompts/), the
// 3x3 grid as one base64 data URL (composed when nine frames came), and a
// strict json_schema response_format; validates the reply (unknown mode or a
// score outside [0,1] is rejected), re-asks once with the error when it is
// not a valid record, and retries 429/5xx/connection errors with backoff.
// The API key and the frames are never logged.
// Thread safety: the backend is immutable; calls may run concurrently.
#pragma once

#include <memory>

#include "locomem/agent/openai_config.h"
#include "locomem/agent/perception_backend.h"
#include "locomem/status.h"

namespace locomem::agent {

/// Final errors of a call: UNAVAILABLE (server unreachable, or 429/5xx after
/// the retries), DEADLINE_EXCEEDED (timeout or request deadline),
/// UNAUTHENTICATED / PERMISSION_DENIED (401 / 403), INVALID_ARGUMENT (server
/// rejected the request with 400/422, or the reply is still not a valid record
/// after the repair attempt; the message names the field), FAILED_PRECONDITION
/// (404 and other 4xx: check base_url and model).
Result<std::shared_ptr<PerceptionBackend>> MakeOpenAiBackend(const OpenAiConfig& cfg);

}  // namespace locomem::agent
