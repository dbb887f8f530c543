// Fuzz target (c): the frame decoder. The input is an encoded grid image;
// limits are smaller than the service's so that each run stays fast (the
// code paths are the same). A decoded grid must give nine equal, non-empty
// frames that compose back into one grid.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core/utils/logger.hpp>
#include <string_view>

#include "locomem/agent/frames.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // libjpeg/libpng warnings on corrupt input would flood the fuzzer's output.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  locomem::agent::FrameLimits limits;
  limits.max_side = 1024;
  limits.max_pixels = 1'000'000;
  limits.min_side = 8;
  (void)locomem::agent::ProbeImage(bytes);
  const auto frames = locomem::agent::DecodeGrid(bytes, limits);
  if (!frames.ok()) {
    if (frames.status().code() != locomem::StatusCode::kInvalidArgument) std::abort();
    return 0;
  }
  for (const auto& f : frames->frames) {
    if (f.empty() || f.size() != frames->frames[0].size()) std::abort();
  }
  if (locomem::agent::ComposeGrid(*frames).empty()) std::abort();
  return 0;
}
