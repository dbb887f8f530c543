// Which embedders a deployment uses (`agent.embedder`), beside embedders.h
// so that the config reader needs the settings only.
#pragma once

#include <chrono>
#include <string>

namespace locomem::agent {

inline constexpr int kDefaultEmbeddingDim = 768;

/// Settings of a remote OpenAI-compatible embeddings endpoint.
struct OpenAiEmbedderConfig {
  std::string base_url =
      "https://api.openai.com/v1";               ///< env LOCOMEM_EMBED_BASE_URL, else LOCOMEM_LLM_BASE_URL
  std::string model = "text-embedding-ada-002";  ///< env LOCOMEM_EMBED_MODEL
  std::string api_key;                           ///< env LOCOMEM_LLM_API_KEY, else OPENAI_API_KEY
  int dim = kDefaultEmbeddingDim;                ///< expected length; a mismatch is an error
  std::chrono::milliseconds timeout{10000};
  int max_attempts = 3;
};

/// Which embedders a deployment uses, by their names in the registry
/// (BuiltinEmbedders(), and a caller's EmbedderRegistry).
struct EmbedderConfig {
  std::string text = "hashed";       ///< "hashed" | "openai" | a registered name
  std::string image = "descriptor";  ///< "descriptor" | a registered name
  int text_dim = kDefaultEmbeddingDim;
  int image_dim = kDefaultEmbeddingDim;
  OpenAiEmbedderConfig openai;
};

}  // namespace locomem::agent
