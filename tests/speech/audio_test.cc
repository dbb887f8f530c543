// Audio decoding: WAV and Ogg/Opus, resampling, and every refused case.
#include "locomem/agent/speech/audio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/installed.h"
#include "support/opus_writer.h"

namespace locomem::agent::speech {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<std::int16_t> Tone(int rate, double seconds, double hz, int channels = 1, double amp = 8000) {
  const auto n = static_cast<std::size_t>(rate * seconds);
  std::vector<std::int16_t> s(n * static_cast<std::size_t>(channels));
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::int16_t>(amp * std::sin(2 * kPi * hz * static_cast<double>(i) / rate));
    for (int c = 0; c < channels; ++c)
      s[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)] = v;
  }
  return s;
}

// Strength of `hz` in `s` (correlation with a sine and a cosine), amplitude units.
double Amplitude(const std::vector<std::int16_t>& s, int rate, double hz) {
  double c = 0, q = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double t = 2 * kPi * hz * static_cast<double>(i) / rate;
    c += s[i] * std::cos(t);
    q += s[i] * std::sin(t);
  }
  return 2.0 * std::sqrt(c * c + q * q) / static_cast<double>(s.size());
}

void ExpectInvalid(const std::string& bytes, const std::string& needle, const AudioLimits& limits = {}) {
  const auto r = DecodeAudio(bytes, limits);
  ASSERT_FALSE(r.ok()) << "accepted, expected '" << needle << "'";
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << r.status().ToString();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
}

TEST(AudioDecode, WavMono16kIsKeptSampleExact) {
  const auto tone = Tone(16000, 1.0, 440);
  const auto audio = DecodeAudio(EncodeWav(tone, 16000));
  ASSERT_TRUE(audio.ok()) << audio.status().ToString();
  EXPECT_EQ(audio->format, "wav");
  EXPECT_EQ(audio->source_rate, 16000);
  EXPECT_EQ(audio->samples, tone);
}

TEST(AudioDecode, StereoIsDownMixedAndEveryRateResampledTo16k) {
  for (int rate : {8000, 11025, 22050, 32000, 44100, 48000}) {
    SCOPED_TRACE(rate);
    const auto audio = DecodeAudio(EncodeWav(Tone(rate, 1.0, 440, 2), rate, 2));
    ASSERT_TRUE(audio.ok()) << audio.status().ToString();
    EXPECT_EQ(audio->source_channels, 2);
    EXPECT_EQ(audio->sample_rate, 16000);
    EXPECT_NEAR(audio->seconds(), 1.0, 0.001);
    // The tone keeps its pitch and level.
    EXPECT_NEAR(Amplitude(audio->samples, 16000, 440), 8000, 160);
  }
}

TEST(AudioResample, RemovesWhatIsAboveTheNewNyquist) {
  // 7 kHz fits at 48 kHz; at 8 kHz (Nyquist 4 kHz) it must be filtered, not aliased to 1 kHz.
  const auto high = Tone(48000, 0.5, 7000);
  const auto down = Resample(high, 48000, 8000);
  EXPECT_EQ(down.size(), 4000u);
  EXPECT_LT(Amplitude(down, 8000, 1000), 80);  // below 1 % of the input
  const auto low = Resample(Tone(48000, 0.5, 1000), 48000, 8000);
  EXPECT_NEAR(Amplitude(low, 8000, 1000), 8000, 160);
}

TEST(AudioDecode, OggOpusMonoAndStereo) {
  for (int channels : {1, 2}) {
    SCOPED_TRACE(channels);
    const std::string ogg = testing::EncodeOggOpus(Tone(48000, 1.5, 440, channels), 48000, channels);
    ASSERT_FALSE(ogg.empty());
    const auto audio = DecodeAudio(ogg);
    ASSERT_TRUE(audio.ok()) << audio.status().ToString();
    EXPECT_EQ(audio->format, "opus");
    EXPECT_NEAR(audio->seconds(), 1.5, 0.03);
    EXPECT_NEAR(Amplitude(audio->samples, 16000, 440), 8000, 800);  // lossy codec
  }
}

TEST(AudioDecode, RefusesUnsupportedFormats) {
  ExpectInvalid("ID3\x03 not audio at all", "unsupported format");
  ExpectInvalid(std::string("\xff\xfb\x90\x64", 4) + std::string(100, 'x'), "unsupported format");
  std::string wav = EncodeWav(Tone(16000, 1.0, 440), 16000);
  std::string float_wav = wav;
  float_wav[20] = 3;  // format tag: IEEE float
  ExpectInvalid(float_wav, "not supported (PCM 16-bit only");
  std::string bits8 = wav;
  bits8[34] = 8;
  bits8[32] = 1;  // block align for 8-bit mono
  ExpectInvalid(bits8, "8-bit samples");
  ExpectInvalid(EncodeWav(Tone(96000, 0.5, 440), 96000), "96000 Hz is not supported");
  ExpectInvalid(EncodeWav(Tone(4000, 0.5, 440), 4000), "4000 Hz is not supported");
  ExpectInvalid(EncodeWav(Tone(16000, 0.5, 440, 3), 16000, 3), "3 channels");
}

TEST(AudioDecode, RefusesMalformedAndTruncatedWav) {
  const std::string wav = EncodeWav(Tone(16000, 1.0, 440), 16000);
  ExpectInvalid(wav.substr(0, 10), "not a RIFF/WAVE");
  ExpectInvalid(wav.substr(0, 30), "truncated inside its 'fmt ' chunk");
  ExpectInvalid(wav.substr(0, 36), "no 'data' chunk");
  ExpectInvalid(wav.substr(0, wav.size() / 2), "truncated: its data chunk declares 32000 bytes");
  std::string no_fmt = wav;
  no_fmt.replace(12, 4, "junk");
  ExpectInvalid(no_fmt, "before its 'fmt ' chunk");
}

TEST(AudioDecode, RefusesSilenceShortAndLongAudio) {
  ExpectInvalid(EncodeWav(std::vector<std::int16_t>(16000, 0), 16000), "every sample is zero");
  ExpectInvalid(EncodeWav(Tone(16000, 1.0, 440, 1, 20), 16000), "silent (loudest 20 ms at");
  ExpectInvalid(EncodeWav(Tone(16000, 0.05, 440), 16000), "shorter than 0.1 s");
  ExpectInvalid(EncodeWav(Tone(16000, 11.0, 440), 16000), "lasts 11 s, longer than the limit of 10 s");
  AudioLimits strict;
  strict.max_seconds = 2.0;
  ExpectInvalid(testing::EncodeOggOpus(Tone(48000, 3.0, 440), 48000, 1), "longer than the limit of 2 s",
                strict);
}

TEST(AudioDecode, RefusesDamagedOpusAndOggWithoutOpus) {
  const std::string ogg = testing::EncodeOggOpus(Tone(48000, 2.0, 440), 48000, 1);
  std::string broken = ogg;
  for (std::size_t i = 200; i < broken.size(); i += 7) broken[i] = static_cast<char>(broken[i] ^ 0x5a);
  const auto r = DecodeAudio(broken);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  ExpectInvalid(ogg.substr(0, 40), "Ogg/Opus");
  // An Ogg Vorbis file (sox writes one) is Ogg, but not Opus.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "locomem_audio_test";
  std::filesystem::create_directories(dir);
  const auto wav_path = dir / "tone.wav";
  std::ofstream(wav_path, std::ios::binary) << EncodeWav(Tone(16000, 1.0, 440), 16000);
  const auto vorbis = dir / "tone.ogg";
  const std::string cmd = "sox " + wav_path.string() + " " + vorbis.string() + " 2>/dev/null";
  LOCOMEM_REQUIRE_INSTALLED(std::system(cmd.c_str()) == 0,
                            "sox is not installed: the Vorbis case is not run");
  std::ifstream in(vorbis, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  ExpectInvalid(bytes.str(), "does not carry Opus");
}

TEST(AudioDecode, SizeLimitIsPayloadTooLarge) {
  AudioLimits limits;
  limits.max_bytes = 1000;
  const auto r = DecodeAudio(EncodeWav(Tone(16000, 1.0, 440), 16000), limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(r.status().reason(), StatusReason::kPayloadTooLarge);
  EXPECT_EQ(CheckAudioSize("", limits).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace locomem::agent::speech
