// Ogg/Opus reader (libopusfile): what wearables stream.
#include <opusfile.h>

#include <memory>

#include "audio_internal.h"

namespace locomem::agent::speech::internal {
namespace {

struct OpusFileDeleter {
  void operator()(OggOpusFile* f) const { op_free(f); }
};

std::string OpenError(int error) {
  switch (error) {
    case OP_ENOTFORMAT:
      return "the Ogg stream does not carry Opus (Vorbis, FLAC and other codecs are not supported)";
    case OP_EBADHEADER:
    case OP_EVERSION:
      return "its Opus header is malformed or of an unsupported version";
    case OP_EBADLINK:
    case OP_EBADTIMESTAMP:
    case OP_EREAD:
    case OP_EFAULT:
      return "the Ogg stream is damaged";
    default:
      return "it is not a readable Ogg/Opus stream (error " + std::to_string(error) + ")";
  }
}

// libopusfile always decodes at 48 kHz.
constexpr int kOpusRate = 48000;

}  // namespace

Result<RawPcm> ReadOpus(std::string_view bytes, double max_seconds) {
  int error = 0;
  std::unique_ptr<OggOpusFile, OpusFileDeleter> file(
      op_open_memory(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), &error));
  if (!file) return InvalidArgument("audio: cannot open Ogg/Opus: " + OpenError(error));
  // The total is known when the stream is complete (its last page has a
  // granule position); a truncated stream may not know it, and the loop
  // below then enforces the limit as it decodes.
  const ogg_int64_t total = op_pcm_total(file.get(), -1);
  if (total > 0 && static_cast<double>(total) / kOpusRate > max_seconds)
    return InvalidArgument("audio: lasts " + Seconds(static_cast<double>(total) / kOpusRate) +
                           ", longer than the limit of " + Seconds(max_seconds));
  RawPcm out;
  out.rate = kOpusRate;
  out.channels = 2;
  const auto max_frames = static_cast<std::size_t>(max_seconds * kOpusRate) + 1;
  std::vector<opus_int16> buf(static_cast<std::size_t>(kOpusRate) / 10 * 2);  // 100 ms stereo
  for (;;) {
    const int n = op_read_stereo(file.get(), buf.data(), static_cast<int>(buf.size()));
    if (n == 0) break;
    if (n == OP_HOLE) continue;  // a gap in the stream: skip it, as players do
    if (n < 0) {
      return InvalidArgument("audio: Ogg/Opus stream is truncated or damaged after " +
                             Seconds(static_cast<double>(out.interleaved.size() / 2) / kOpusRate) +
                             " (error " + std::to_string(n) + ")");
    }
    out.interleaved.insert(out.interleaved.end(), buf.begin(), buf.begin() + 2 * n);
    if (out.interleaved.size() / 2 > max_frames)
      return InvalidArgument("audio: lasts longer than the limit of " + Seconds(max_seconds));
  }
  if (out.interleaved.empty()) return InvalidArgument("audio: Ogg/Opus stream holds no audio");
  return out;
}

}  // namespace locomem::agent::speech::internal
