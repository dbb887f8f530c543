// Text and image embedders (one interface each). Outputs are L2-normalised.
#pragma once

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
};

}  // namespace locomem::agent
