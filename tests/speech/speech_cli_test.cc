// The speech tools as a user runs them: locomem-synth --audio renders a walk
// with speech, `locomem transcribe` recognises it (scored against the
// rendered references, and against sclite when sctk is installed),
// `locomem predict --audio` and `locomem eval --audio-dir` use it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "locomem/agent/speech/word_errors.h"
#include "locomem/synth/speech.h"
#include "support/fake_openai_server.h"
#include "support/installed.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// "words (id)" lines by id.
std::map<std::string, std::string> ReadTrn(const fs::path& p) {
  std::map<std::string, std::string> out;
  std::istringstream in(Slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    const auto open = line.rfind(" (");
    if (open == std::string::npos || line.back() != ')') continue;
    out[line.substr(open + 2, line.size() - open - 3)] = line.substr(0, open);
  }
  return out;
}

class SpeechCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                              "flite or sox is not installed: no speech to render");
    LOCOMEM_REQUIRE_INSTALLED(fs::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin"),
                              "pocketsphinx-en-us is not installed");
    dir_ = fs::temp_directory_path() / ("locomem-speech-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  int Run(const std::string& binary, const std::vector<std::string>& args, std::string& out) {
    ChildProcess::Options o;
    o.path = BinaryPath(binary);
    o.args = args;
    o.log_file = (dir_ / ("log" + std::to_string(runs_++) + ".txt")).string();
    std::string err;
    auto child = ChildProcess::Start(o, &err);
    EXPECT_NE(child, nullptr) << err;
    if (!child) return -1;
    const auto code = child->Wait(std::chrono::seconds(300));
    out = child->Log();
    if (!code) child->Kill();
    return code.value_or(-1);
  }

  fs::path dir_;
  int runs_ = 0;
};

TEST_F(SpeechCliTest, SynthSpeaksTranscribeHearsPredictAndEvalUseIt) {
  std::string out;
  const fs::path walk = dir_ / "walk";
  ASSERT_EQ(Run("synth/locomem-synth",
                {"--out", walk.string(), "--events", "8", "--seed", "5", "--audio", "--voices", "slt,rms",
                 "--noise", "pink", "--snr", "30"},
                out),
            0)
      << out;
  const fs::path audio = walk / "audio";
  const auto reference = ReadTrn(audio / "reference.trn");
  ASSERT_EQ(reference.size(), 8u);
  EXPECT_NE(Slurp(audio / "manifest.tsv").find("\trms\t1\tpink\t30"), std::string::npos);

  // transcribe: one line per file, and the sclite hypothesis file.
  std::vector<std::string> args = {"transcribe", "--trn", (dir_ / "hyp.trn").string()};
  for (const auto& [id, text] : reference) args.push_back((audio / (id + ".wav")).string());
  ASSERT_EQ(Run("clients/cli/locomem", args, out), 0) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n') >= 8, true) << out;
  const auto hyp = ReadTrn(dir_ / "hyp.trn");
  agent::speech::WordErrors total;
  for (const auto& [id, text] : reference) total += agent::speech::CountWordErrors(text, hyp.at(id));
  // A smoke bound (eight short commands, two voices, 30 dB): accuracy is measured in docs/SPEECH.md.
  EXPECT_LE(total.rate(), 0.5) << out;
  // Our scorer counts as sclite does.
  if (std::system("command -v sctk >/dev/null 2>&1") == 0) {
    const std::string cmd = "sctk sclite -r " + (audio / "reference.trn").string() + " trn -h " +
                            (dir_ / "hyp.trn").string() + " trn -i rm -o sum stdout > " +
                            (dir_ / "sclite.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string sum = Slurp(dir_ / "sclite.txt");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        sum, m, std::regex(R"(Sum/Avg\s*\|\s*\d+\s+(\d+)\s*\|[^|]*?(\d+\.\d)\s+\d+\.\d\s*\|)")))
        << sum;
    EXPECT_EQ(std::stoi(m[1]), total.reference_words);
    EXPECT_NEAR(std::stod(m[2]), 100.0 * total.rate(), 0.051) << sum;
  }

  // --noise-suppression picks the level; an unknown one is refused, named.
  const std::string one = (audio / (reference.begin()->first + ".wav")).string();
  ASSERT_EQ(Run("clients/cli/locomem", {"transcribe", "--noise-suppression", "off", "--json", one}, out), 0)
      << out;
  EXPECT_NE(out.find("\"text\""), std::string::npos) << out;
  EXPECT_NE(Run("clients/cli/locomem", {"transcribe", "--noise-suppression", "loud", one}, out), 0);
  EXPECT_NE(out.find("--noise-suppression"), std::string::npos) << out;

  // predict --audio: the utterance is the command; the JSON reports it.
  const std::string first = reference.begin()->first;
  ASSERT_EQ(Run("clients/cli/locomem",
                {"predict", "--grid", (walk / "images" / (first + ".jpg")).string(), "--audio",
                 (audio / (first + ".wav")).string(), "--json"},
                out),
            0)
      << out;
  const auto j = nlohmann::json::parse(out.substr(out.find('{')), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["transcript"]["text"], hyp.at(first));
  EXPECT_EQ(j["transcript"]["usedAsCommand"], true);
  // Not audio: refused, named.
  std::ofstream(dir_ / "notes.wav") << "just some text";
  EXPECT_EQ(Run("clients/cli/locomem",
                {"predict", "--grid", (walk / "images" / (first + ".jpg")).string(), "--audio",
                 (dir_ / "notes.wav").string()},
                out),
            2);
  EXPECT_NE(out.find("unsupported format"), std::string::npos) << out;

  // eval --audio-dir: the walk evaluated from its speech.
  ASSERT_EQ(Run("clients/cli/locomem",
                {"eval", "--data", walk.string(), "--audio-dir", audio.string(), "--conditions", "nomem",
                 "--quiet"},
                out),
            0)
      << out;
  EXPECT_NE(out.find("NoMem"), std::string::npos) << out;
  fs::remove(audio / (first + ".wav"));
  EXPECT_NE(Run("clients/cli/locomem",
                {"eval", "--data", walk.string(), "--audio-dir", audio.string(), "--conditions", "nomem",
                 "--quiet"},
                out),
            0);
  EXPECT_NE(out.find("no utterance for event " + first), std::string::npos) << out;
}

/// One second of a 440 Hz tone, 16 kHz mono 16-bit PCM WAV.
std::string ToneWav() {
  const int rate = 16000, n = rate;
  std::string pcm;
  for (int i = 0; i < n; ++i) {
    const auto v = static_cast<std::int16_t>(8000 * std::sin(2 * M_PI * 440.0 * i / rate));
    pcm.push_back(static_cast<char>(v & 0xff));
    pcm.push_back(static_cast<char>((v >> 8) & 0xff));
  }
  auto u32 = [](std::uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
  auto u16 = [](std::uint16_t v) { return std::string{char(v), char(v >> 8)}; };
  return "RIFF" + u32(36 + static_cast<std::uint32_t>(pcm.size())) + "WAVEfmt " + u32(16) + u16(1) + u16(1) +
         u32(rate) + u32(rate * 2) + u16(2) + u16(16) + "data" + u32(static_cast<std::uint32_t>(pcm.size())) +
         pcm;
}

// `locomem transcribe` reads its configuration as every subcommand does: the
// file, then the environment (here the recogniser's API key).
TEST(TranscribeCli, TakesTheRecognisersKeyFromTheEnvironment) {
  FakeOpenAiServer fake;
  fake.SetDefault(FakeOpenAiServer::Transcription("climbing down the ladder"), kTranscriptionsPath);
  const fs::path dir = fs::temp_directory_path() / ("locomem-transcribe-env-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "clip.wav", std::ios::binary) << ToneWav();
  std::ofstream(dir / "agent.yaml") << "speech:\n  recognizer: openai\n  fallback:\n    enabled: false\n"
                                    << "  openai:\n    base_url: " << fake.base_url() << "\n";
  ChildProcess::Options o;
  o.path = BinaryPath("clients/cli/locomem");
  o.args = {"transcribe", "--config", (dir / "agent.yaml").string(), (dir / "clip.wav").string()};
  o.env = {{"LOCOMEM_ASR_API_KEY", "sk-from-the-environment-0123"}, {"OPENAI_API_KEY", ""}};
  o.log_file = (dir / "log.txt").string();
  std::string err;
  auto child = ChildProcess::Start(o, &err);
  ASSERT_NE(child, nullptr) << err;
  const auto code = child->Wait(std::chrono::seconds(60));
  const std::string log = child->Log();
  EXPECT_EQ(code.value_or(-1), 0) << log;
  EXPECT_NE(log.find("climbing down the ladder"), std::string::npos) << log;
  const auto requests = fake.requests();
  ASSERT_FALSE(requests.empty()) << log;
  EXPECT_EQ(requests.front().header("Authorization"), "Bearer sk-from-the-environment-0123");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace locomem::testing
