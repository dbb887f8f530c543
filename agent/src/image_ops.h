// Internal: small image helpers shared by the local backend and the local
// image embedder.
#pragma once

#include <opencv2/imgproc.hpp>

namespace locomem::agent {

/// Anti-aliased downscale of `src` to side x side. OpenCV 4.6's INTER_AREA is
/// slow for non-integer ratios (233 -> 64 costs ~0.4 ms per frame, 117 -> 64
/// about a quarter of the whole frame analysis), so a source larger than the
/// target is first resized bilinearly to exactly 2*side (down, or slightly up
/// for sources between side and 2*side) and then area-averaged by the integer
/// factor 2, which takes OpenCV's fast path and gives nearly the same pixels.
inline void Downscale(const cv::Mat& src, cv::Mat& dst, int side) {
  if (src.cols == 2 * side && src.rows == 2 * side) {
    cv::resize(src, dst, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  } else if (src.cols > side && src.rows > side) {
    cv::Mat mid;
    cv::resize(src, mid, cv::Size(2 * side, 2 * side), 0, 0, cv::INTER_LINEAR);
    cv::resize(mid, dst, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  } else {
    cv::resize(src, dst, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  }
}

}  // namespace locomem::agent
