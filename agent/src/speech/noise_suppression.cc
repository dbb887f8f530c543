// WebRTC noise suppression of one utterance (see noise_suppression.h).
#include "noise_suppression.h"

#include <webrtc/modules/audio_processing/include/audio_processing.h>
#include <webrtc/modules/interface/module_common_types.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>

namespace locomem::agent::speech::internal {

Result<NoiseSuppressionLevel> ParseNoiseSuppressionLevel(std::string_view name) {
  if (name == "off") return NoiseSuppressionLevel::kOff;
  if (name == "low") return NoiseSuppressionLevel::kLow;
  if (name == "moderate") return NoiseSuppressionLevel::kModerate;
  if (name == "high") return NoiseSuppressionLevel::kHigh;
  if (name == "very_high") return NoiseSuppressionLevel::kVeryHigh;
  return InvalidArgument("speech.pocketsphinx.noise_suppression: '" + std::string(name) +
                         "' is not one of off, low, moderate, high, very_high");
}

namespace {

webrtc::NoiseSuppression::Level WebRtcLevel(NoiseSuppressionLevel level) {
  switch (level) {
    case NoiseSuppressionLevel::kLow:
      return webrtc::NoiseSuppression::kLow;
    case NoiseSuppressionLevel::kModerate:
      return webrtc::NoiseSuppression::kModerate;
    case NoiseSuppressionLevel::kVeryHigh:
      return webrtc::NoiseSuppression::kVeryHigh;
    case NoiseSuppressionLevel::kHigh:
    case NoiseSuppressionLevel::kOff:
      break;
  }
  return webrtc::NoiseSuppression::kHigh;
}

}  // namespace

Result<std::vector<std::int16_t>> SuppressNoise(const std::vector<std::int16_t>& samples, int sample_rate,
                                                NoiseSuppressionLevel level, int prime_ms) {
  if (level == NoiseSuppressionLevel::kOff || samples.empty()) return samples;
  if (sample_rate != 8000 && sample_rate != 16000 && sample_rate != 32000 && sample_rate != 48000)
    return InvalidArgument("noise suppression needs 8, 16, 32 or 48 kHz audio, not " +
                           std::to_string(sample_rate));
  // One processor per utterance: it keeps the noise estimate, which must not
  // leak from one worker's utterance into another's.
  std::unique_ptr<webrtc::AudioProcessing> apm(webrtc::AudioProcessing::Create());
  if (apm == nullptr) return Internal("noise suppression: WebRTC audio processing could not be created");
  // Only the noise suppressor: no echo canceller, gain control, high-pass
  // filter or voice detection (the recogniser's front end does its own).
  apm->high_pass_filter()->Enable(false);
  apm->echo_cancellation()->Enable(false);
  apm->echo_control_mobile()->Enable(false);
  apm->gain_control()->Enable(false);
  apm->level_estimator()->Enable(false);
  apm->voice_detection()->Enable(false);
  if (const int err = apm->noise_suppression()->Enable(true); err != 0)
    return Internal("noise suppression: WebRTC refused to enable its suppressor (error " +
                    std::to_string(err) + ")");
  if (const int err = apm->noise_suppression()->set_level(WebRtcLevel(level)); err != 0)
    return Internal("noise suppression: WebRTC refused the level (error " + std::to_string(err) + ")");

  // The suppressor works on 10 ms frames; the last one is padded with zeros.
  const std::size_t frame = static_cast<std::size_t>(sample_rate) / 100;
  std::vector<std::int16_t> out(samples);
  out.resize((samples.size() + frame - 1) / frame * frame, 0);
  webrtc::AudioFrame buffer;
  auto process = [&](std::int16_t* data) -> Status {
    buffer.sample_rate_hz_ = sample_rate;
    buffer.num_channels_ = 1;
    buffer.samples_per_channel_ = frame;
    std::memcpy(buffer.data_, data, frame * sizeof(std::int16_t));
    if (const int err = apm->ProcessStream(&buffer); err != 0)
      return Internal("noise suppression: WebRTC failed on a frame (error " + std::to_string(err) + ")");
    std::memcpy(data, buffer.data_, frame * sizeof(std::int16_t));
    return Status::Ok();
  };
  // The warm-up takes at most a quarter of the utterance, so that a short
  // command with little lead-in does not teach the estimate its own speech.
  const std::size_t wanted =
      static_cast<std::size_t>(std::max(0, prime_ms)) * static_cast<std::size_t>(sample_rate) / 1000;
  const std::size_t primed = std::min(wanted, samples.size() / 4) / frame * frame;
  std::vector<std::int16_t> scratch(frame);
  for (std::size_t at = 0; at < primed; at += frame) {
    std::copy_n(out.begin() + static_cast<std::ptrdiff_t>(at), frame, scratch.begin());
    LOCOMEM_RETURN_IF_ERROR(process(scratch.data()));
  }
  for (std::size_t at = 0; at < out.size(); at += frame) LOCOMEM_RETURN_IF_ERROR(process(out.data() + at));
  out.resize(samples.size());
  return out;
}

}  // namespace locomem::agent::speech::internal
