#include "jpeg_decoder.h"

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include <csetjmp>
#include <cstdio>
#include <string>

namespace locomem::agent {
namespace {

/// libjpeg reports a fatal error by calling error_exit, which must not
/// return: it jumps back to the decode's setjmp with the message kept.
struct ErrorJump {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void JumpOnError(j_common_ptr info) {
  auto* err = reinterpret_cast<ErrorJump*>(info->err);
  info->err->format_message(info, err->message);
  std::longjmp(err->jump, 1);
}

/// Warnings (for example corrupt data libjpeg can decode around) are not
/// printed: the frame checks have refused truncated files before the decode.
void IgnoreMessage(j_common_ptr, int) {}

enum class Outcome { kDecoded, kNotTaken, kFailed };

/// The libjpeg calls, in one frame with trivially destructible locals only:
/// a longjmp out of libjpeg skips no destructor. `out` is the caller's.
Outcome Decode(const unsigned char* data, unsigned long size, int reduction, cv::Mat& out, char* message) {
  jpeg_decompress_struct info;
  ErrorJump err;
  info.err = jpeg_std_error(&err.manager);
  err.manager.error_exit = JumpOnError;
  err.manager.emit_message = IgnoreMessage;
  err.message[0] = '\0';
  if (setjmp(err.jump) != 0) {
    std::snprintf(message, JMSG_LENGTH_MAX, "%s", err.message);
    jpeg_destroy_decompress(&info);
    return Outcome::kFailed;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, size);
  jpeg_read_header(&info, TRUE);
  if (info.num_components != 1 && info.num_components != 3) {
    jpeg_destroy_decompress(&info);
    return Outcome::kNotTaken;
  }
  info.scale_num = 1;
  info.scale_denom = static_cast<unsigned int>(reduction);
  info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  out.create(static_cast<int>(info.output_height), static_cast<int>(info.output_width), CV_8UC3);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out.ptr<unsigned char>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return Outcome::kDecoded;
}

}  // namespace

Result<std::optional<cv::Mat>> DecodeJpegBgr(std::string_view bytes, int reduction) {
  if (reduction != 1 && reduction != 2 && reduction != 4 && reduction != 8)
    return InvalidArgument("JPEG decode scale must be 1/1, 1/2, 1/4 or 1/8, got 1/" +
                           std::to_string(reduction));
  cv::Mat out;
  char message[JMSG_LENGTH_MAX];
  switch (Decode(reinterpret_cast<const unsigned char*>(bytes.data()),
                 static_cast<unsigned long>(bytes.size()), reduction, out, message)) {
    case Outcome::kDecoded:
      return std::optional<cv::Mat>(std::move(out));
    case Outcome::kNotTaken:
      return std::optional<cv::Mat>();
    case Outcome::kFailed:
      break;
  }
  return InvalidArgument(std::string("libjpeg: ") + message);
}

}  // namespace locomem::agent
