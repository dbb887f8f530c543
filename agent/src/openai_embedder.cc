// Remote text embeddings through an OpenAI-compatible /embeddings endpoint,
// and the embedder factory.
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "hashing.h"
#include "http_client.h"
#include "locomem/agent/embedders.h"
#include "text_util.h"

namespace locomem::agent {

OpenAiTextEmbedder::OpenAiTextEmbedder(OpenAiEmbedderConfig cfg) : cfg_(std::move(cfg)) {}

Result<std::vector<float>> OpenAiTextEmbedder::Embed(std::string_view input) {
  if (text::Trim(input).empty()) return InvalidArgument("text to embed is empty");
  nlohmann::json body = {{"model", cfg_.model}, {"input", std::string(input)}, {"encoding_format", "float"}};
  http::Request req;
  req.url = http::JoinUrl(cfg_.base_url, "embeddings");
  req.headers = {"Content-Type: application/json"};
  if (!cfg_.api_key.empty()) req.headers.push_back("Authorization: Bearer " + cfg_.api_key);
  req.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  req.timeout = cfg_.timeout;
  http::RetryPolicy policy;
  policy.max_attempts = cfg_.max_attempts;
  const http::RetryOutcome out = http::PostWithRetry(std::move(req), policy, std::nullopt);
  const http::Upstream upstream{"embeddings", "embeddings server"};
  LOCOMEM_RETURN_IF_ERROR(http::UpstreamStatus(out, upstream));
  const http::Response& resp = *out.last;
  const auto j = nlohmann::json::parse(resp.body, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("data") || !j["data"].is_array() ||
      j["data"].empty() || !j["data"][0].is_object() || !j["data"][0].contains("embedding") ||
      !j["data"][0]["embedding"].is_array()) {
    return http::MalformedReply(upstream, "has no data[0].embedding array", resp.body);
  }
  std::vector<float> v;
  for (const auto& x : j["data"][0]["embedding"]) {
    if (!x.is_number()) return http::MalformedReply(upstream, "contains a non-number", resp.body);
    v.push_back(x.get<float>());
  }
  if (static_cast<int>(v.size()) != cfg_.dim) {
    return Internal("embeddings reply has dimension " + std::to_string(v.size()) + ", configured " +
                    std::to_string(cfg_.dim));
  }
  if (!hashing::L2Normalise(v)) return Internal("embeddings reply is a zero vector");
  return v;
}

}  // namespace locomem::agent
