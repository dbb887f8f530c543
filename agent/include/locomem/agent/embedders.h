// The concrete embedders and a factory that picks one by name.
//
// Local embedders need no weights and no network and are deterministic: the
// same input always gives the same vector, on any machine (FNV-1a hashing, no
// std::hash). Every output is L2-normalised (a zero vector is never returned).
// Thread safety: all embedders here are immutable after construction and may
// be used concurrently.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "locomem/agent/embedder.h"
#include "locomem/agent/embedder_config.h"
#include "locomem/status.h"

namespace locomem::agent {

/// Word unigrams + word bigrams + character 3..5-grams inside each word of
/// the lower-cased text (function words such as "I'm", "the" weigh 0.25),
/// hashed (signed feature hashing) into `dim` buckets.
class HashedTextEmbedder final : public TextEmbedder {
 public:
  explicit HashedTextEmbedder(int dim = kDefaultEmbeddingDim);
  [[nodiscard]] int dimension() const override { return dim_; }
  /// INVALID_ARGUMENT for an empty text.
  Result<std::vector<float>> Embed(std::string_view text) override;

 private:
  int dim_;
};

/// The pooled place descriptor of the nine frames (no weights): the mean of
/// the per-frame descriptors of locomem/agent/place_descriptor.h (HOG, colour
/// and luminance layout), unit length. 372 native values, zero-padded to
/// `dim`, or folded by signed feature hashing when `dim` is smaller.
/// Deterministic. The LTM image index searches it to propose candidates; the
/// frame sets decide among them (set similarity).
class ImageDescriptorEmbedder final : public ImageEmbedder {
 public:
  explicit ImageDescriptorEmbedder(int dim = kDefaultEmbeddingDim);
  [[nodiscard]] int dimension() const override { return dim_; }
  /// INVALID_ARGUMENT when a frame is missing.
  Result<std::vector<float>> Embed(const Frames& frames) override;
  /// Pools `frame_set` (DescribeFrameSet of `frames`) instead of describing
  /// the frames again; the same vector as Embed(frames).
  Result<std::vector<float>> EmbedDescribed(const Frames& frames, std::span<const float> frame_set) override;

 private:
  /// The pooled descriptor laid out in `dim_` values (padded or folded).
  std::vector<float> FromPooled(const std::vector<float>& native) const;
  int dim_;
};

/// `POST {base_url}/embeddings {model, input, encoding_format:"float"}`, with
/// retries on 429/5xx/connection errors. Errors as the LLM client's:
/// UNAVAILABLE (unreachable, 429/5xx after the retries, or a reply without an
/// embedding array), DEADLINE_EXCEEDED (timeout), UNAUTHENTICATED /
/// PERMISSION_DENIED (401/403), INVALID_ARGUMENT (empty text, or 400/422),
/// FAILED_PRECONDITION (404 and other 4xx); INTERNAL (a wrong dimension or a zero vector).
class OpenAiTextEmbedder final : public TextEmbedder {
 public:
  explicit OpenAiTextEmbedder(OpenAiEmbedderConfig cfg);
  [[nodiscard]] int dimension() const override { return cfg_.dim; }
  Result<std::vector<float>> Embed(std::string_view text) override;

 private:
  OpenAiEmbedderConfig cfg_;
};

/// Embedders by name. The built-in ones (hashed, openai; descriptor) are one
/// such registry (BuiltinEmbedders()); a caller may pass extra ones (e.g. an
/// experiment's image embedder), owned by the caller, not global.
struct EmbedderRegistry {
  std::map<std::string, std::function<Result<std::shared_ptr<TextEmbedder>>(const EmbedderConfig&)>> text;
  std::map<std::string, std::function<Result<std::shared_ptr<ImageEmbedder>>(const EmbedderConfig&)>> image;
};

/// The built-in embedders: text "hashed" (HashedTextEmbedder) and "openai"
/// (OpenAiTextEmbedder of EmbedderConfig::openai), image "descriptor"
/// (ImageDescriptorEmbedder). Immutable.
const EmbedderRegistry& BuiltinEmbedders();

/// The embedder EmbedderConfig names, looked up in `extra` (which may
/// replace a built-in), then in BuiltinEmbedders(). INVALID_ARGUMENT for an
/// unknown name (listing the known ones) or a dimension outside [8, 8192].
Result<std::shared_ptr<TextEmbedder>> MakeTextEmbedder(const EmbedderConfig& cfg,
                                                       const EmbedderRegistry* extra = nullptr);
Result<std::shared_ptr<ImageEmbedder>> MakeImageEmbedder(const EmbedderConfig& cfg,
                                                         const EmbedderRegistry* extra = nullptr);

}  // namespace locomem::agent
