// flite + sox rendering and the noise generators (see speech.h).
#include "locomem/synth/speech.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "locomem/agent/speech/audio.h"
#include "locomem/agent/speech/word_errors.h"

namespace locomem::synth {
namespace {

namespace fs = std::filesystem;

/// A private temporary directory, removed with its files.
class WorkDir {
 public:
  WorkDir() {
    std::string pattern = (fs::temp_directory_path() / "locomem-speech-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~WorkDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Result<std::string> ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return FailedPrecondition("cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double Rms(const std::vector<std::int16_t>& s) {
  double sum = 0;
  for (std::int16_t v : s) sum += static_cast<double>(v) * v;
  return s.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(s.size()));
}

}  // namespace

Status ValidateSpeechOptions(const SpeechOptions& o) {
  if (o.noise != "none" && o.noise != "pink" && o.noise != "site")
    return InvalidArgument("noise must be none, pink or site, not '" + o.noise + "'");
  if (!(o.speed >= 0.5 && o.speed <= 2.0)) return InvalidArgument("speed must be in [0.5, 2]");
  if (!std::isfinite(o.snr_db)) return InvalidArgument("snr must be a finite number of dB");
  if (o.voice.empty() ||
      o.voice.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    return InvalidArgument("voice '" + o.voice + "' is not a flite voice name");
  return Status::Ok();
}

bool SpeechToolsAvailable() {
  return std::system("command -v flite >/dev/null 2>&1 && command -v sox >/dev/null 2>&1") == 0;
}

Result<std::string> RenderSpeech(const std::string& text, const SpeechOptions& o) {
  LOCOMEM_RETURN_IF_ERROR(ValidateSpeechOptions(o));
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    return InvalidArgument("nothing to say: empty text");
  WorkDir dir;
  if (dir.path().empty()) return Internal("cannot create a temporary directory for flite");
  const fs::path txt = dir.path() / "text.txt", raw = dir.path() / "flite.wav",
                 out = dir.path() / "speech.wav";
  std::ofstream(txt) << text << "\n";
  const std::string flite = "flite -voice " + o.voice + " -f " + Quote(txt.string()) + " -o " +
                            Quote(raw.string()) + " >/dev/null 2>&1";
  if (std::system(flite.c_str()) != 0)
    return FailedPrecondition("flite failed (is the Debian package flite installed, and '" + o.voice +
                              "' one of the voices of `flite -lv`?)");
  // sox: tempo keeps the pitch; the output is what the recogniser takes.
  std::string sox = "sox " + Quote(raw.string()) + " -r 16000 -c 1 -b 16 " + Quote(out.string());
  if (std::fabs(o.speed - 1.0) > 1e-9) sox += " tempo -s " + std::to_string(o.speed);
  sox += " >/dev/null 2>&1";
  if (std::system(sox.c_str()) != 0)
    return FailedPrecondition("sox failed (is the Debian package sox installed?)");
  LOCOMEM_ASSIGN_OR_RETURN(const std::string wav, ReadAll(out));
  if (o.noise == "none") return wav;
  agent::speech::AudioLimits limits;
  limits.max_seconds = 600;
  LOCOMEM_ASSIGN_OR_RETURN(const auto audio, agent::speech::DecodeAudio(wav, limits));
  const auto mixed = MixAtSnr(audio.samples, MakeNoise(o.noise, audio.samples.size(), o.seed), o.snr_db);
  return agent::speech::EncodeWav(mixed, audio.sample_rate);
}

std::vector<double> MakeNoise(const std::string& kind, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> white(0.0, 1.0);
  std::vector<double> out(n);
  // Paul Kellet's economy pink filter (within 0.05 dB of 1/f above 9 Hz at 44.1 kHz).
  double b0 = 0, b1 = 0, b2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = white(rng);
    b0 = 0.99765 * b0 + w * 0.0990460;
    b1 = 0.96300 * b1 + w * 0.2965164;
    b2 = 0.57000 * b2 + w * 1.0526913;
    out[i] = b0 + b1 + b2 + w * 0.1848;
  }
  if (kind == "site") {
    constexpr double kPi = 3.14159265358979323846;
    std::uniform_real_distribution<double> gap(0.3, 0.9);
    std::size_t next = 0;
    double impact = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / agent::speech::kRecognizerRate;
      out[i] = 0.6 * out[i] + 0.8 * std::sin(2 * kPi * 100 * t) + 0.3 * std::sin(2 * kPi * 200 * t);
      if (i == next) {
        impact = 12.0;
        next = i + static_cast<std::size_t>(gap(rng) * agent::speech::kRecognizerRate);
      }
      out[i] += impact * white(rng);
      impact *= 0.997;  // a hammer blow rings out in ~20 ms
    }
  }
  double sum = 0;
  for (double v : out) sum += v * v;
  const double rms = n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 1.0;
  for (double& v : out) v /= rms > 0 ? rms : 1.0;
  return out;
}

std::vector<std::int16_t> MixAtSnr(const std::vector<std::int16_t>& speech, const std::vector<double>& noise,
                                   double snr_db) {
  const double gain = Rms(speech) / std::pow(10.0, snr_db / 20.0);  // noise has unit RMS
  std::vector<std::int16_t> out(speech.size());
  for (std::size_t i = 0; i < speech.size(); ++i) {
    const double v = speech[i] + gain * (i < noise.size() ? noise[i] : 0.0);
    out[i] = static_cast<std::int16_t>(std::lround(std::clamp(v, -32768.0, 32767.0)));
  }
  return out;
}

Result<int> WriteSpeech(const std::string& out_dir, const std::vector<Utterance>& utterances,
                        const SpeechPlan& plan) {
  if (plan.voices.empty() || plan.speeds.empty())
    return InvalidArgument("give at least one voice and one speed");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Internal("cannot create " + out_dir + ": " + ec.message());
  std::ofstream reference(fs::path(out_dir) / "reference.trn", std::ios::trunc);
  std::ofstream manifest(fs::path(out_dir) / "manifest.tsv", std::ios::trunc);
  manifest << "id\tvoice\tspeed\tnoise\tsnr_db\n";
  int written = 0;
  for (std::size_t i = 0; i < utterances.size(); ++i) {
    const Utterance& u = utterances[i];
    SpeechOptions o;
    o.voice = plan.voices[i % plan.voices.size()];
    o.speed = plan.speeds[(i / plan.voices.size()) % plan.speeds.size()];
    o.noise = plan.noise;
    o.snr_db = plan.snr_db;
    o.seed = plan.seed + i;
    LOCOMEM_ASSIGN_OR_RETURN(const std::string wav, RenderSpeech(u.text, o));
    const fs::path path = fs::path(out_dir) / (u.id + ".wav");
    std::ofstream(path, std::ios::binary | std::ios::trunc) << wav;
    reference << agent::speech::NormalizeSpeechText(u.text) << " (" << u.id << ")\n";
    manifest << u.id << "\t" << o.voice << "\t" << o.speed << "\t" << o.noise << "\t"
             << (o.noise == "none" ? std::string("-") : std::to_string(o.snr_db)) << "\n";
    ++written;
  }
  if (!reference || !manifest) return Internal("cannot write the reference or manifest in " + out_dir);
  return written;
}

}  // namespace locomem::synth
