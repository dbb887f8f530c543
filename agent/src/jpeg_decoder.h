// Internal: JPEG decoding straight through libjpeg(-turbo), for the frames.
//
// It asks libjpeg for what cv::imdecode asks it (the same scale, BGR output,
// the default DCT and upsampling), so the pixels are the same to the bit
// (tests/agent/frames_test.cc compares them), in about two thirds of the
// time: OpenCV 4.6 adds a copy and a per-pixel pass of its own.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string_view>

#include "locomem/status.h"

namespace locomem::agent {

/// Decodes a JPEG of 1 (grey) or 3 (YCbCr/RGB) components to 8-bit BGR at
/// 1/`reduction` scale (1, 2, 4 or 8; libjpeg's output is ceil(side /
/// reduction)). nullopt for a JPEG this path does not take (CMYK/YCCK,
/// whose colour conversion OpenCV does itself): decode it with cv::imdecode.
/// INVALID_ARGUMENT, with libjpeg's message, for bytes libjpeg refuses.
Result<std::optional<cv::Mat>> DecodeJpegBgr(std::string_view bytes, int reduction);

}  // namespace locomem::agent
