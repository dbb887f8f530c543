// RIFF/WAVE reader: PCM 16-bit only, every malformed case named.
#include <cstdio>
#include <cstring>
#include <optional>

#include "audio_internal.h"

namespace locomem::agent::speech::internal {
namespace {

std::uint32_t U32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(u[0]) | (static_cast<std::uint32_t>(u[1]) << 8) |
         (static_cast<std::uint32_t>(u[2]) << 16) | (static_cast<std::uint32_t>(u[3]) << 24);
}
std::uint16_t U16(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint16_t>(u[0] | (u[1] << 8));
}

constexpr std::uint16_t kFormatPcm = 1;
constexpr std::uint16_t kFormatExtensible = 0xFFFE;
// A streaming writer that cannot seek back leaves the data size at its maximum.
constexpr std::uint32_t kUnknownSize = 0xFFFFFFFFu;

struct Format {
  std::uint16_t tag = 0;
  int channels = 0;
  int rate = 0;
  int bits = 0;
  int block_align = 0;
};

Status CheckFormat(const Format& f) {
  if (f.tag != kFormatPcm)
    return InvalidArgument("audio: WAV encoding " + std::to_string(f.tag) +
                           " is not supported (PCM 16-bit only; format 3 is float, 6/7 are A-/u-law)");
  if (f.bits != 16)
    return InvalidArgument("audio: WAV with " + std::to_string(f.bits) +
                           "-bit samples is not supported (PCM 16-bit only)");
  if (f.channels != 1 && f.channels != 2)
    return InvalidArgument("audio: WAV with " + std::to_string(f.channels) +
                           " channels is not supported (mono or stereo)");
  if (f.rate < 8000 || f.rate > 48000)
    return InvalidArgument("audio: WAV sample rate " + std::to_string(f.rate) +
                           " Hz is not supported (8000-48000 Hz)");
  if (f.block_align != f.channels * 2)
    return InvalidArgument("audio: WAV block alignment " + std::to_string(f.block_align) +
                           " does not match " + std::to_string(f.channels) + " channel(s) of 16-bit samples");
  return Status::Ok();
}

Result<Format> ParseFmt(const char* p, std::uint32_t size) {
  if (size < 16)
    return InvalidArgument("audio: WAV 'fmt ' chunk is " + std::to_string(size) + " bytes (16 needed)");
  Format f;
  f.tag = U16(p);
  f.channels = U16(p + 2);
  f.rate = static_cast<int>(U32(p + 4));
  f.block_align = U16(p + 12);
  f.bits = U16(p + 14);
  if (f.tag == kFormatExtensible) {
    // WAVE_FORMAT_EXTENSIBLE: the real format is the first two bytes of the
    // sub-format GUID (at offset 24 of the chunk).
    if (size < 40) return InvalidArgument("audio: WAV extensible 'fmt ' chunk is shorter than 40 bytes");
    f.tag = U16(p + 24);
  }
  return f;
}

}  // namespace

Result<RawPcm> ReadWav(std::string_view bytes, double max_seconds) {
  if (bytes.size() < 12 || std::memcmp(bytes.data(), "RIFF", 4) != 0 ||
      std::memcmp(bytes.data() + 8, "WAVE", 4) != 0)
    return InvalidArgument("audio: not a RIFF/WAVE file");
  std::optional<Format> fmt;
  std::size_t pos = 12;
  while (pos + 8 <= bytes.size()) {
    const char* head = bytes.data() + pos;
    const std::uint32_t size = U32(head + 4);
    const std::size_t body = pos + 8;
    const std::size_t left = bytes.size() - body;
    if (std::memcmp(head, "fmt ", 4) == 0) {
      if (size > left) return InvalidArgument("audio: WAV is truncated inside its 'fmt ' chunk");
      LOCOMEM_ASSIGN_OR_RETURN(fmt, ParseFmt(bytes.data() + body, size));
      LOCOMEM_RETURN_IF_ERROR(CheckFormat(*fmt));
    } else if (std::memcmp(head, "data", 4) == 0) {
      if (!fmt) return InvalidArgument("audio: WAV 'data' chunk comes before its 'fmt ' chunk");
      std::size_t n = size;
      if (size == kUnknownSize) {
        n = left;
      } else if (size > left) {
        return InvalidArgument("audio: WAV is truncated: its data chunk declares " + std::to_string(size) +
                               " bytes but " + std::to_string(left) + " follow");
      }
      n -= n % static_cast<std::size_t>(fmt->block_align);  // a partial last frame is dropped
      const double seconds = static_cast<double>(n) / fmt->block_align / fmt->rate;
      if (seconds > max_seconds)
        return InvalidArgument("audio: lasts " + Seconds(seconds) + ", longer than the limit of " +
                               Seconds(max_seconds));
      RawPcm out;
      out.rate = fmt->rate;
      out.channels = fmt->channels;
      out.interleaved.resize(n / 2);
      for (std::size_t i = 0; i < out.interleaved.size(); ++i)
        out.interleaved[i] = static_cast<std::int16_t>(U16(bytes.data() + body + 2 * i));
      return out;
    }
    // Chunks are padded to an even size.
    const std::size_t step = 8 + static_cast<std::size_t>(size) + (size & 1u);
    if (step > bytes.size() - pos) break;
    pos += step;
  }
  return InvalidArgument(fmt ? "audio: WAV has no 'data' chunk (truncated?)"
                             : "audio: WAV has no 'fmt ' chunk (truncated?)");
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

}  // namespace locomem::agent::speech::internal
