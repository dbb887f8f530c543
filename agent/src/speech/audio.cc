// DecodeAudio: container sniffing, down-mix, resampling and the checks that
// make an utterance worth recognising.
#include "locomem/agent/speech/audio.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "audio_internal.h"

namespace locomem::agent::speech {
namespace {

using internal::RawPcm;
using internal::Seconds;

std::vector<std::int16_t> DownMix(const RawPcm& pcm) {
  if (pcm.channels == 1) return pcm.interleaved;
  std::vector<std::int16_t> mono(pcm.interleaved.size() / 2);
  for (std::size_t i = 0; i < mono.size(); ++i) {
    const int sum = pcm.interleaved[2 * i] + pcm.interleaved[2 * i + 1];
    mono[i] = static_cast<std::int16_t>(sum / 2);
  }
  return mono;
}

std::string Hex(std::string_view bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 8); ++i) {
    const auto b = static_cast<unsigned char>(bytes[i]);
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
  }
  return out;
}

}  // namespace

Status CheckAudioSize(std::string_view bytes, const AudioLimits& limits, std::string_view field) {
  if (bytes.empty()) return InvalidArgument(std::string(field) + ": empty");
  if (bytes.size() > limits.max_bytes)
    return PayloadTooLarge(std::string(field) + ": " + std::to_string(bytes.size()) +
                           " bytes, larger than the limit of " + std::to_string(limits.max_bytes) +
                           " bytes (speech.max_audio_bytes)");
  return Status::Ok();
}

Result<Audio> DecodeAudio(std::string_view bytes, const AudioLimits& limits) {
  LOCOMEM_RETURN_IF_ERROR(CheckAudioSize(bytes, limits));
  Result<RawPcm> raw = InvalidArgument("");
  Audio audio;
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "RIFF", 4) == 0) {
    raw = internal::ReadWav(bytes, limits.max_seconds);
    audio.format = "wav";
  } else if (bytes.size() >= 4 && std::memcmp(bytes.data(), "OggS", 4) == 0) {
    raw = internal::ReadOpus(bytes, limits.max_seconds);
    audio.format = "opus";
  } else {
    return InvalidArgument("audio: unsupported format (send WAV PCM 16-bit or Ogg/Opus); the bytes begin " +
                           Hex(bytes));
  }
  if (!raw.ok()) return raw.status();
  audio.source_rate = raw->rate;
  audio.source_channels = raw->channels;
  audio.samples = Resample(DownMix(*raw), raw->rate, kRecognizerRate);
  const double seconds = audio.seconds();
  if (seconds < limits.min_seconds)
    return InvalidArgument("audio: lasts " + Seconds(seconds) + ", shorter than " +
                           Seconds(limits.min_seconds) + ": nothing to recognise");
  if (seconds > limits.max_seconds)
    return InvalidArgument("audio: lasts " + Seconds(seconds) + ", longer than the limit of " +
                           Seconds(limits.max_seconds));
  const double level = PeakWindowDbfs(audio.samples, audio.sample_rate);
  if (!(level >= limits.silence_dbfs)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "audio: silent (loudest 20 ms at %.1f dBFS, below %.0f dBFS)", level,
                  limits.silence_dbfs);
    return InvalidArgument(std::isfinite(level) ? buf : "audio: silent (every sample is zero)");
  }
  return audio;
}

double PeakWindowDbfs(std::span<const std::int16_t> samples, int sample_rate) {
  const std::size_t window = std::max<std::size_t>(1, static_cast<std::size_t>(sample_rate) / 50);
  double best = 0.0;
  for (std::size_t start = 0; start < samples.size(); start += window / 2) {
    const std::size_t end = std::min(samples.size(), start + window);
    double sum = 0.0;
    for (std::size_t i = start; i < end; ++i) sum += static_cast<double>(samples[i]) * samples[i];
    best = std::max(best, sum / static_cast<double>(end - start));
    if (end == samples.size()) break;
  }
  if (best <= 0.0) return -std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(best / (32768.0 * 32768.0));
}

std::string EncodeWav(std::span<const std::int16_t> samples, int sample_rate, int channels) {
  std::string out;
  const auto put32 = [&out](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  const auto put16 = [&out](std::uint16_t v) {
    out += static_cast<char>(v & 0xFF);
    out += static_cast<char>(v >> 8);
  };
  const auto data_bytes = static_cast<std::uint32_t>(samples.size() * 2);
  out += "RIFF";
  put32(36 + data_bytes);
  out += "WAVEfmt ";
  put32(16);
  put16(1);
  put16(static_cast<std::uint16_t>(channels));
  put32(static_cast<std::uint32_t>(sample_rate));
  put32(static_cast<std::uint32_t>(sample_rate * channels * 2));
  put16(static_cast<std::uint16_t>(channels * 2));
  put16(16);
  out += "data";
  put32(data_bytes);
  for (std::int16_t s : samples) put16(static_cast<std::uint16_t>(s));
  return out;
}

}  // namespace locomem::agent::speech
