// Internal: noise suppression of an utterance before the embedded recogniser.
//
// PocketSphinx's acoustic model was trained on clean speech; site noise turns
// commands into other words (pink noise at 20 dB SNR more than doubles the
// word error rate). WebRTC's noise suppressor (Debian
// libwebrtc-audio-processing, the one browsers and conferencing use) estimates
// the noise spectrum frame by frame and attenuates it (a Wiener-type gain
// per frequency band). An utterance arrives as a file, so the estimate would
// start cold: the first `prime_ms` (the lead-in before the worker speaks, at
// most a quarter of the utterance) are processed once beforehand and that
// output is thrown away, which gives the estimate a head start; the whole
// utterance is then processed and kept.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent::speech::internal {

enum class NoiseSuppressionLevel { kOff, kLow, kModerate, kHigh, kVeryHigh };

/// "off" | "low" | "moderate" | "high" | "very_high"; INVALID_ARGUMENT otherwise.
Result<NoiseSuppressionLevel> ParseNoiseSuppressionLevel(std::string_view name);

/// `samples` (mono, `sample_rate` Hz: 8000, 16000, 32000 or 48000) with the
/// noise suppressed; the same length (the suppressor delays its output by a
/// few milliseconds, which the recogniser does not mind). kOff returns them
/// unchanged. INVALID_ARGUMENT for another rate, INTERNAL when the suppressor
/// fails.
Result<std::vector<std::int16_t>> SuppressNoise(const std::vector<std::int16_t>& samples, int sample_rate,
                                                NoiseSuppressionLevel level, int prime_ms);

}  // namespace locomem::agent::speech::internal
