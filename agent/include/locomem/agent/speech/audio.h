// Spoken-command audio: decoding, resampling and validation.
//
// A wearable sends one utterance per event as a WAV file (PCM 16-bit, mono or
// stereo, 8-48 kHz) or an Ogg/Opus stream. DecodeAudio turns it into 16 kHz
// mono 16-bit samples, the recogniser's input, and refuses what cannot be a
// spoken command with INVALID_ARGUMENT naming the problem: an unknown or
// unsupported format, a malformed or truncated file, silence, audio too
// short or longer than AudioLimits::max_seconds. Bytes over
// AudioLimits::max_bytes are PAYLOAD_TOO_LARGE (HTTP 413).
// Pure functions, thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent::speech {

/// The recogniser's sample rate.
inline constexpr int kRecognizerRate = 16000;

struct AudioLimits {
  std::size_t max_bytes = 4u << 20;  ///< encoded size; larger: PAYLOAD_TOO_LARGE
  double max_seconds = 10.0;         ///< longer utterances: INVALID_ARGUMENT
  double min_seconds = 0.1;          ///< shorter: INVALID_ARGUMENT (nothing to recognise)
  /// The loudest 20 ms window must reach this level (dB relative to full
  /// scale), else the audio is silent.
  double silence_dbfs = -50.0;
};

/// Decoded utterance: mono, 16-bit, kRecognizerRate.
struct Audio {
  std::vector<std::int16_t> samples;
  int sample_rate = kRecognizerRate;
  std::string format;       ///< "wav" or "opus"
  int source_rate = 0;      ///< rate of the sent file
  int source_channels = 0;  ///< channels of the sent file
  [[nodiscard]] double seconds() const {
    return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0.0;
  }
};

/// PAYLOAD_TOO_LARGE when `bytes` exceed limits.max_bytes; INVALID_ARGUMENT
/// when empty. `field` names the input in the message ("audio").
Status CheckAudioSize(std::string_view bytes, const AudioLimits& limits, std::string_view field = "audio");

/// Decodes, down-mixes, resamples to 16 kHz and validates (see above).
Result<Audio> DecodeAudio(std::string_view bytes, const AudioLimits& limits = {});

/// Band-limited (windowed-sinc) resampling of mono samples from `from_hz` to
/// `to_hz` (both in [1000, 192000]). Identity when the rates are equal.
std::vector<std::int16_t> Resample(std::span<const std::int16_t> in, int from_hz, int to_hz);

/// Level of the loudest 20 ms window, dB relative to full scale (-inf for
/// digital silence).
double PeakWindowDbfs(std::span<const std::int16_t> samples, int sample_rate);

/// A PCM 16-bit WAV file of interleaved `samples` (tests, tools).
std::string EncodeWav(std::span<const std::int16_t> samples, int sample_rate, int channels = 1);

}  // namespace locomem::agent::speech
