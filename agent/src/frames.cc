// Frame decoding: byte limits first, then header dimensions, then the pixels.
#include "locomem/agent/frames.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "jpeg_decoder.h"

namespace locomem::agent {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t ReadBe32(std::string_view b, std::size_t pos) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[pos])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[pos + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[pos + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[pos + 3]));
}

int ReadBe16(std::string_view b, std::size_t pos) {
  return (static_cast<unsigned char>(b[pos]) << 8) | static_cast<unsigned char>(b[pos + 1]);
}

bool IsPng(std::string_view b) {
  if (b.size() < 8) return false;
  for (std::size_t i = 0; i < 8; ++i) {
    if (static_cast<unsigned char>(b[i]) != kPngSignature[i]) return false;
  }
  return true;
}

bool IsJpeg(std::string_view b) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xFF &&
         static_cast<unsigned char>(b[1]) == 0xD8;
}

Result<ImageInfo> ProbePng(std::string_view b) {
  // Signature (8) + chunk length (4) + "IHDR" (4) + width (4) + height (4).
  if (b.size() < 24 || b.substr(12, 4) != "IHDR")
    return InvalidArgument("PNG header is truncated or has no IHDR chunk");
  const std::uint32_t w = ReadBe32(b, 16);
  const std::uint32_t h = ReadBe32(b, 20);
  if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) {
    return InvalidArgument("PNG header declares invalid dimensions " + std::to_string(w) + "x" +
                           std::to_string(h));
  }
  return ImageInfo{"png", static_cast<int>(w), static_cast<int>(h)};
}

bool IsSofMarker(unsigned char m) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

// libjpeg decodes a JPEG cut short with only a warning (the missing rows
// come out grey), so a truncated upload would be "seen" as a half-grey grid.
// Refuse it instead: walk the segments after the frame header to the first
// start of scan, then require the end-of-image marker after it (0xFF 0xD9
// cannot occur inside entropy-coded data, where 0xFF is always stuffed).
Status CheckJpegComplete(std::string_view b, std::size_t pos) {
  while (pos + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[pos]) != 0xFF)
      return InvalidArgument("JPEG marker structure is corrupt");
    const unsigned char marker = static_cast<unsigned char>(b[pos + 1]);
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0xDA) {
      if (b.find("\xFF\xD9", pos + 2) == std::string_view::npos)
        return InvalidArgument("JPEG data is truncated (no end-of-image marker after the scan)");
      return Status::Ok();
    }
    if (marker == 0xD9) return InvalidArgument("JPEG ends before its first scan");
    pos += 2 + static_cast<std::size_t>(ReadBe16(b, pos + 2));
  }
  return InvalidArgument("JPEG data is truncated (it ends before the first scan)");
}

Result<ImageInfo> ProbeJpeg(std::string_view b) {
  std::size_t pos = 2;
  while (pos + 1 < b.size()) {
    if (static_cast<unsigned char>(b[pos]) != 0xFF)
      return InvalidArgument("JPEG marker structure is corrupt");
    while (pos < b.size() && static_cast<unsigned char>(b[pos]) == 0xFF) ++pos;  // fill bytes
    if (pos >= b.size()) break;
    const unsigned char marker = static_cast<unsigned char>(b[pos]);
    ++pos;
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no payload
    if (marker == 0xD9 || marker == 0xDA) break;  // EOI / start of scan before any SOF
    if (pos + 2 > b.size()) break;
    const int len = ReadBe16(b, pos);
    if (len < 2) return InvalidArgument("JPEG segment length is corrupt");
    if (IsSofMarker(marker)) {
      if (pos + 7 > b.size()) break;
      const int h = ReadBe16(b, pos + 3);
      const int w = ReadBe16(b, pos + 5);
      if (w == 0 || h == 0) {
        return InvalidArgument("JPEG header declares invalid dimensions " + std::to_string(w) + "x" +
                               std::to_string(h));
      }
      LOCOMEM_RETURN_IF_ERROR(CheckJpegComplete(b, pos + static_cast<std::size_t>(len)));
      return ImageInfo{"jpeg", w, h};
    }
    pos += static_cast<std::size_t>(len);
  }
  return InvalidArgument("JPEG header is truncated or has no frame (SOF) marker");
}

/// A decoded image and its size as received.
struct Decoded {
  cv::Mat image;
  ImageInfo info;
};

/// The libjpeg scale denominator (1, 2, 4 or 8) for an image whose smallest
/// frame is `frame_side` pixels: the coarsest that keeps it >= working_side.
int ReductionFor(const ImageInfo& info, int frame_side, int working_side) {
  if (info.format != "jpeg" || working_side <= 0) return 1;
  for (int d : {8, 4, 2}) {
    if (frame_side / d >= working_side) return d;
  }
  return 1;
}

int ReadFlags(int reduction) {
  const int base = cv::IMREAD_IGNORE_ORIENTATION;
  switch (reduction) {
    case 2:
      return base | cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return base | cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return base | cv::IMREAD_REDUCED_COLOR_8;
    default:
      return base | cv::IMREAD_COLOR;
  }
}

/// Checks the encoded bytes and header against the limits, then decodes.
/// `what` names the image in messages ("grid", "frame 4 of 9"); `tiles` is
/// the number of frames per side (3 for a grid, 1 for a frame), used to
/// choose the decode scale.
Result<Decoded> DecodeOne(std::string_view bytes, const FrameLimits& limits, const std::string& what,
                          int tiles) {
  if (bytes.empty()) return InvalidArgument(what + " is empty");
  LOCOMEM_RETURN_IF_ERROR(CheckEncodedSize(bytes, limits, what));
  auto info = ProbeImage(bytes);
  if (!info.ok())
    return InvalidArgument(what + " is not a decodable JPEG/PNG image (" + info.status().message() + ")");
  if (info->width > limits.max_side || info->height > limits.max_side) {
    return InvalidArgument(what + " is " + std::to_string(info->width) + "x" + std::to_string(info->height) +
                           " pixels; the largest side allowed is " + std::to_string(limits.max_side));
  }
  if (static_cast<std::int64_t>(info->width) * info->height > limits.max_pixels) {
    return InvalidArgument(what + " has " +
                           std::to_string(static_cast<std::int64_t>(info->width) * info->height) +
                           " pixels, more than the limit of " + std::to_string(limits.max_pixels));
  }
  const int reduction = ReductionFor(*info, std::min(info->width, info->height) / tiles, limits.working_side);
  cv::Mat decoded;
  if (info->format == "jpeg") {
    auto jpeg = DecodeJpegBgr(bytes, reduction);
    if (!jpeg.ok())
      return InvalidArgument(what + " is not a decodable JPEG/PNG image (" + jpeg.status().message() + ")");
    if (jpeg->has_value()) decoded = std::move(**jpeg);
  }
  if (decoded.empty()) {
    try {
      const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
      decoded = cv::imdecode(raw, ReadFlags(reduction));
    } catch (const cv::Exception& e) {
      return InvalidArgument(what + " is not a decodable JPEG/PNG image (" + e.what() + ")");
    }
  }
  if (decoded.empty()) return InvalidArgument(what + " is not a decodable JPEG/PNG image");
  // libjpeg's scaled output is ceil(side / reduction).
  const int want_w = (info->width + reduction - 1) / reduction;
  const int want_h = (info->height + reduction - 1) / reduction;
  if (decoded.cols != want_w || decoded.rows != want_h) {
    return InvalidArgument(what + " decodes to " + std::to_string(decoded.cols * reduction) + "x" +
                           std::to_string(decoded.rows * reduction) + " but its header declares " +
                           std::to_string(info->width) + "x" + std::to_string(info->height));
  }
  return Decoded{std::move(decoded), *info};
}

}  // namespace

Status CheckEncodedSize(std::string_view bytes, const FrameLimits& limits, const std::string& what) {
  if (bytes.size() <= limits.max_encoded_bytes) return Status::Ok();
  // PayloadTooLarge: the client must send less (REST 413), not retry later.
  return PayloadTooLarge(what + " is " + std::to_string(bytes.size()) +
                         " bytes, more than the per-image limit of " +
                         std::to_string(limits.max_encoded_bytes) + " bytes (frames.max_encoded_bytes)");
}

Result<ImageInfo> ProbeImage(std::string_view bytes) {
  if (IsPng(bytes)) return ProbePng(bytes);
  if (IsJpeg(bytes)) return ProbeJpeg(bytes);
  return InvalidArgument("bytes are neither PNG nor JPEG (unknown signature)");
}

Result<Frames> DecodeGrid(std::string_view bytes, const FrameLimits& limits) {
  LOCOMEM_ASSIGN_OR_RETURN(Decoded d, DecodeOne(bytes, limits, "grid", 3));
  if (d.info.width / 3 < limits.min_side || d.info.height / 3 < limits.min_side) {
    return InvalidArgument("grid is " + std::to_string(d.info.width) + "x" + std::to_string(d.info.height) +
                           " pixels: its 3x3 tiles would be " + std::to_string(d.info.width / 3) + "x" +
                           std::to_string(d.info.height / 3) + ", smaller than the minimum frame side of " +
                           std::to_string(limits.min_side));
  }
  const cv::Mat& grid = d.image;
  const int tile_w = grid.cols / 3;
  const int tile_h = grid.rows / 3;
  Frames out;
  out.from_grid = true;
  out.source_frame_width = d.info.width / 3;
  out.source_frame_height = d.info.height / 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int x = static_cast<int>(std::lround(c * grid.cols / 3.0));
      const int y = static_cast<int>(std::lround(r * grid.rows / 3.0));
      const int w = std::min(tile_w, grid.cols - x);
      const int h = std::min(tile_h, grid.rows - y);
      cv::Mat tile = grid(cv::Rect(x, y, w, h));
      if (w != tile_w || h != tile_h) cv::resize(tile, tile, cv::Size(tile_w, tile_h));
      out.frames[static_cast<std::size_t>(r * 3 + c)] = tile.clone();
    }
  }
  out.encoded.emplace_back(bytes);
  return out;
}

Result<Frames> DecodeFrames(const std::vector<std::string>& frames, const FrameLimits& limits) {
  if (frames.size() != static_cast<std::size_t>(kFrameCount)) {
    return InvalidArgument("expected " + std::to_string(kFrameCount) + " frames, got " +
                           std::to_string(frames.size()));
  }
  Frames out;
  out.from_grid = false;
  for (int i = 0; i < kFrameCount; ++i) {
    const std::string what = "frame " + std::to_string(i + 1) + " of " + std::to_string(kFrameCount);
    LOCOMEM_ASSIGN_OR_RETURN(Decoded d, DecodeOne(frames[static_cast<std::size_t>(i)], limits, what, 1));
    const int w = d.info.width;
    const int h = d.info.height;
    if (w < limits.min_side || h < limits.min_side) {
      return InvalidArgument(what + " is " + std::to_string(w) + "x" + std::to_string(h) +
                             " pixels, smaller than the minimum side of " + std::to_string(limits.min_side));
    }
    if (i == 0) {
      out.source_frame_width = w;
      out.source_frame_height = h;
    } else if (w != out.source_frame_width || h != out.source_frame_height) {
      return InvalidArgument(what + " is " + std::to_string(w) + "x" + std::to_string(h) +
                             " but frame 1 is " + std::to_string(out.source_frame_width) + "x" +
                             std::to_string(out.source_frame_height) +
                             "; all frames must have the same size");
    } else if (d.image.size() != out.frames[0].size()) {
      // Same size as received but decoded at another scale (a PNG among
      // JPEGs): bring it to the first frame's working size.
      cv::resize(d.image, d.image, out.frames[0].size(), 0, 0, cv::INTER_AREA);
    }
    out.frames[static_cast<std::size_t>(i)] = std::move(d.image);
  }
  out.encoded = frames;
  return out;
}

cv::Mat ComposeGrid(const Frames& frames) {
  const cv::Size size = frames.frames[0].size();
  for (const cv::Mat& f : frames.frames) {
    if (f.empty() || f.size() != size || f.type() != frames.frames[0].type()) return {};
  }
  std::vector<cv::Mat> rows;
  for (int r = 0; r < 3; ++r) {
    cv::Mat row;
    cv::hconcat(std::vector<cv::Mat>{frames.frames[static_cast<std::size_t>(r * 3)],
                                     frames.frames[static_cast<std::size_t>(r * 3 + 1)],
                                     frames.frames[static_cast<std::size_t>(r * 3 + 2)]},
                row);
    rows.push_back(std::move(row));
  }
  cv::Mat grid;
  cv::vconcat(rows, grid);
  return grid;
}

}  // namespace locomem::agent
