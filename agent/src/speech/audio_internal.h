// Internal: the container readers behind DecodeAudio.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "locomem/agent/speech/audio.h"
#include "locomem/status.h"

namespace locomem::agent::speech::internal {

/// Interleaved PCM as read from a container, before down-mixing/resampling.
struct RawPcm {
  std::vector<std::int16_t> interleaved;
  int rate = 0;
  int channels = 0;
};

/// RIFF/WAVE with PCM 16-bit samples (format 1, or WAVE_FORMAT_EXTENSIBLE
/// with the PCM sub-format), 1 or 2 channels, 8-48 kHz. Refuses a file whose
/// declared duration exceeds `max_seconds` before copying its samples.
Result<RawPcm> ReadWav(std::string_view bytes, double max_seconds);

/// Ogg/Opus through libopusfile (decoded at 48 kHz, stereo down-mixed later).
Result<RawPcm> ReadOpus(std::string_view bytes, double max_seconds);

/// "12.3 s" style duration text for messages.
std::string Seconds(double s);

}  // namespace locomem::agent::speech::internal
