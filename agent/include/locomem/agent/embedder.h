// Text and image embedders (one interface each). Outputs are L2-normalised.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "locomem/agent/frames.h"
#include "locomem/status.h"

namespace locomem::agent {

class TextEmbedder {
 public:
  virtual ~TextEmbedder() = default;
  [[nodiscard]] virtual int dimension() const = 0;
  virtual Result<std::vector<float>> Embed(std::string_view text) = 0;
};

class ImageEmbedder {
 public:
  virtual ~ImageEmbedder() = default;
  [[nodiscard]] virtual int dimension() const = 0;
  virtual Result<std::vector<float>> Embed(const Frames& frames) = 0;
  /// Embed(frames) when the caller already holds the frames' place
  /// descriptors (`frame_set`, from DescribeFrameSet): an embedder built on
  /// them pools these instead of describing the frames a second time. The
  /// default ignores them.
  virtual Result<std::vector<float>> EmbedDescribed(const Frames& frames, std::span<const float> frame_set) {
    (void)frame_set;
    return Embed(frames);
  }
};

}  // namespace locomem::agent
