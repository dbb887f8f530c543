// The embedded recogniser: the domain language model against the generic
// one on flite renderings of the project's own synthetic commands, the
// confidence, and a site's own words.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "locomem/agent/speech/pocketsphinx_recognizer.h"
#include "locomem/agent/speech/word_errors.h"
#include "locomem/synth/speech.h"
#include "locomem/synth/synth.h"
#include "support/installed.h"

namespace locomem::agent::speech {
namespace {

namespace fs = std::filesystem;

// Models are loaded once for the whole suite (as a process does).
class RecognizerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin")) return;
    PocketSphinxConfig domain;
    auto d = MakePocketSphinxRecognizer(domain);
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    domain_ = new std::shared_ptr<SpeechRecognizer>(*d);
    PocketSphinxConfig generic;
    generic.language_model = "generic";
    auto g = MakePocketSphinxRecognizer(generic);
    ASSERT_TRUE(g.ok()) << g.status().ToString();
    generic_ = new std::shared_ptr<SpeechRecognizer>(*g);
  }
  static void TearDownTestSuite() {
    delete domain_;
    delete generic_;
    domain_ = generic_ = nullptr;
  }
  void SetUp() override {
    LOCOMEM_REQUIRE_INSTALLED(domain_ != nullptr, "pocketsphinx-en-us is not installed");
    LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                              "flite or sox is not installed: nothing to render");
  }

  static Audio Render(const std::string& text, const synth::SpeechOptions& o = {}) {
    auto wav = synth::RenderSpeech(text, o);
    EXPECT_TRUE(wav.ok()) << wav.status().ToString();
    auto audio = DecodeAudio(wav.ok() ? *wav : std::string());
    EXPECT_TRUE(audio.ok()) << audio.status().ToString();
    return audio.ok() ? *audio : Audio{};
  }

  static std::shared_ptr<SpeechRecognizer>* domain_;
  static std::shared_ptr<SpeechRecognizer>* generic_;
};
std::shared_ptr<SpeechRecognizer>* RecognizerTest::domain_ = nullptr;
std::shared_ptr<SpeechRecognizer>* RecognizerTest::generic_ = nullptr;

std::vector<std::string> SyntheticCommands() {
  synth::WalkOptions walk;
  walk.events = 200;
  walk.seed = 7;
  auto events = synth::PlanWalk(walk);
  std::set<std::string> unique;
  for (const auto& e : *events) unique.insert(e.command);
  return {unique.begin(), unique.end()};
}

TEST_F(RecognizerTest, DomainModelBeatsTheGenericOneOnRenderedSyntheticCommands) {
  WordErrors domain, generic;
  const auto commands = SyntheticCommands();
  ASSERT_GE(commands.size(), 30u);
  for (const std::string& c : commands) {
    const Audio audio = Render(c);
    auto d = (*domain_)->Transcribe(audio, {});
    auto g = (*generic_)->Transcribe(audio, {});
    ASSERT_TRUE(d.ok()) << c << ": " << d.status().ToString();
    domain += CountWordErrors(c, d->text);
    if (g.ok()) {
      generic += CountWordErrors(c, g->text);
    } else {
      generic += CountWordErrors(c, "");
    }
  }
  std::printf("%zu commands, %d words: WER domain %.3f, generic %.3f\n", commands.size(),
              domain.reference_words, domain.rate(), generic.rate());
  EXPECT_LE(domain.rate(), 0.5 * generic.rate());
  EXPECT_LE(domain.rate(), 0.08);
}

std::vector<std::string> UnseenSiteCommands() {
  std::ifstream in(std::string(LOCOMEM_SOURCE_DIR) + "/tests/speech/data/unseen_site_commands.txt");
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() != '#') out.push_back(line);
  }
  return out;
}

// Phrasings the corpus was not written from, several with words outside it,
// in the three voices: the domain model must still hear them clearly better
// than the generic one (it heard them worse before the corpus had sequencing,
// statements, purposes and surfaces).
TEST_F(RecognizerTest, DomainModelBeatsTheGenericOneOnUnseenPhrasingsInThreeVoices) {
  const auto commands = UnseenSiteCommands();
  ASSERT_GE(commands.size(), 40u) << "tests/speech/data/unseen_site_commands.txt";
  WordErrors domain, generic;
  for (const char* voice : {"slt", "rms", "awb"}) {
    synth::SpeechOptions o;
    o.voice = voice;
    for (const std::string& c : commands) {
      const Audio audio = Render(c, o);
      auto d = (*domain_)->Transcribe(audio, {});
      auto g = (*generic_)->Transcribe(audio, {});
      domain += CountWordErrors(c, d.ok() ? d->text : "");
      generic += CountWordErrors(c, g.ok() ? g->text : "");
    }
  }
  std::printf("%zu unseen commands x 3 voices, %d words: WER domain %.3f, generic %.3f\n", commands.size(),
              domain.reference_words, domain.rate(), generic.rate());
  EXPECT_LE(domain.rate(), 0.8 * generic.rate());
}

TEST_F(RecognizerTest, TranscriptHasTextConfidenceAndTiming) {
  const auto t = (*domain_)->Transcribe(Render("I'm climbing down the vertical ladder."), {});
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  std::printf("heard '%s' (%.2f) in %.1f ms\n", t->text.c_str(), t->confidence, t->decode_ms);
  EXPECT_LE(CountWordErrors("I'm climbing down the vertical ladder.", t->text).errors(), 1) << t->text;
  EXPECT_EQ(t->recognizer, "pocketsphinx");
  EXPECT_GT(t->confidence, 0.5);
  EXPECT_LE(t->confidence, 1.0);
  EXPECT_GT(t->decode_ms, 0.0);
  EXPECT_NEAR(t->audio_seconds, 2.4, 0.6);
}

TEST_F(RecognizerTest, NoiseLowersTheConfidence) {
  double clean = 0, noisy = 0;
  const std::vector<std::string> texts = {"I'm stepping over the pipe.", "Going up the fixed ladder.",
                                          "I'm sitting down.", "Walking down the staircase."};
  for (const auto& text : texts) {
    synth::SpeechOptions o;
    const auto c = (*domain_)->Transcribe(Render(text, o), {});
    o.noise = "pink";
    o.snr_db = 0;
    const auto n = (*domain_)->Transcribe(Render(text, o), {});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    clean += c->confidence;
    noisy += n.ok() ? n->confidence : 0.0;
  }
  std::printf("mean confidence clean %.3f, pink noise at 0 dB %.3f\n", clean / 4, noisy / 4);
  EXPECT_LT(noisy, clean);
}

// One decoder serves every session: what it heard before (another worker's
// utterance in loud noise) must not change how it hears the next one.
TEST_F(RecognizerTest, AnUtteranceIsHeardTheSameWhateverTheDecoderHeardBefore) {
  synth::SpeechOptions noisy;
  noisy.voice = "rms";
  noisy.noise = "pink";
  noisy.snr_db = 20;
  const std::vector<std::string> texts = {"Standing up.", "I'm heading down.", "I'm going up the stairs."};
  std::vector<Transcript> first;
  for (const auto& text : texts) {
    auto t = (*domain_)->Transcribe(Render(text, noisy), {});
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    first.push_back(*t);
  }
  synth::SpeechOptions loud = noisy;
  loud.snr_db = 0;
  loud.voice = "awb";
  for (const char* other : {"Walking over to the truck.", "Ducking under the beam.", "Climbing down."})
    (void)(*domain_)->Transcribe(Render(other, loud), {});
  for (std::size_t i = 0; i < texts.size(); ++i) {
    auto again = (*domain_)->Transcribe(Render(texts[i], noisy), {});
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    EXPECT_EQ(again->text, first[i].text) << texts[i];
    EXPECT_DOUBLE_EQ(again->confidence, first[i].confidence) << texts[i];
  }
}

// Site noise is suppressed before recognition: in pink noise at 10 dB SNR the
// default recogniser hears clearly better than one with suppression off, and
// on clean audio it hears as well.
TEST_F(RecognizerTest, NoiseSuppressionHearsNoisyCommandsBetter) {
  PocketSphinxConfig off;
  off.noise_suppression = "off";
  auto unsuppressed = MakePocketSphinxRecognizer(off);
  ASSERT_TRUE(unsuppressed.ok()) << unsuppressed.status().ToString();
  const std::vector<std::string> commands = {"I'm climbing down the ladder.",  "Stepping over the pipe.",
                                             "I'm going up the stairs.",       "Ducking under the beam.",
                                             "I'm sitting down on the bench.", "Walking over to the truck.",
                                             "Heading down the staircase.",    "I'm standing up.",
                                             "Crouching under the duct.",      "Going up the fixed ladder.",
                                             "Stepping over these boxes.",     "Walking straight ahead."};
  WordErrors noisy_on, noisy_off, clean_on, clean_off;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    synth::SpeechOptions o;
    o.voice = i % 2 == 0 ? "rms" : "awb";
    const Audio clean = Render(commands[i], o);
    o.noise = "pink";
    o.snr_db = 10;
    o.seed = 100 + i;
    const Audio noisy = Render(commands[i], o);
    auto heard = [&](const std::shared_ptr<SpeechRecognizer>& r, const Audio& a) {
      auto t = r->Transcribe(a, {});
      return t.ok() ? t->text : std::string();
    };
    noisy_on += CountWordErrors(commands[i], heard(*domain_, noisy));
    noisy_off += CountWordErrors(commands[i], heard(*unsuppressed, noisy));
    clean_on += CountWordErrors(commands[i], heard(*domain_, clean));
    clean_off += CountWordErrors(commands[i], heard(*unsuppressed, clean));
  }
  std::printf("pink 10 dB: WER suppressed %.3f, not %.3f; clean: %.3f, %.3f\n", noisy_on.rate(),
              noisy_off.rate(), clean_on.rate(), clean_off.rate());
  EXPECT_LE(noisy_on.rate(), 0.75 * noisy_off.rate());
  EXPECT_LE(clean_on.rate(), clean_off.rate() + 0.05);
}

// Several decoders, used from several threads at once: every one hears the
// same utterance the same way, and audio shorter than one suppressor frame
// or than the warm-up is handled (refused or heard, never a crash).
TEST_F(RecognizerTest, EveryDecoderHearsAnUtteranceAlikeAndTinyAudioIsHandled) {
  PocketSphinxConfig two;
  two.decoders = 2;
  auto made = MakePocketSphinxRecognizer(two);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  const std::shared_ptr<SpeechRecognizer> recognizer = *made;
  synth::SpeechOptions noisy;
  noisy.voice = "awb";
  noisy.noise = "pink";
  noisy.snr_db = 20;
  const Audio utterance = Render("I'm heading down the stairs.", noisy);
  noisy.snr_db = 0;
  const Audio loud = Render("Walking over to the truck.", noisy);
  auto reference = recognizer->Transcribe(utterance, {});
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  std::vector<std::string> texts(4);
  std::vector<double> confidences(4, -1.0);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    threads.emplace_back([&, i] {
      (void)recognizer->Transcribe(loud, {});
      auto t = recognizer->Transcribe(utterance, {});
      if (t.ok()) {
        texts[i] = t->text;
        confidences[i] = t->confidence;
      }
    });
  }
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(texts[i], reference->text) << i;
    EXPECT_DOUBLE_EQ(confidences[i], reference->confidence) << i;
  }
  for (std::size_t n : {1u, 50u, 160u, 1000u}) {
    Audio tiny;
    tiny.samples.assign(utterance.samples.begin() + 8000, utterance.samples.begin() + 8000 + n);
    auto t = recognizer->Transcribe(tiny, {});
    EXPECT_TRUE(t.ok() || t.status().code() == StatusCode::kInvalidArgument)
        << n << ": " << t.status().ToString();
  }
}

TEST_F(RecognizerTest, ASiteAddsItsOwnWordsWithPronunciations) {
  const fs::path dir = fs::temp_directory_path() / "locomem_site_words";
  fs::create_directories(dir);
  std::ofstream(dir / "phrases.txt") << "# our site\nclimbing the zorbex tower\ngoing up the zorbex tower\n";
  PocketSphinxConfig cfg;
  cfg.site_phrases_file = (dir / "phrases.txt").string();
  // Without a pronunciation the made-up word cannot be heard: refused, named.
  auto refused = MakePocketSphinxRecognizer(cfg);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("zorbex"), std::string::npos) << refused.status().message();
  std::ofstream(dir / "dict.txt") << "zorbex Z AO R B EH K S\n";
  cfg.site_dictionary_file = (dir / "dict.txt").string();
  auto site = MakePocketSphinxRecognizer(cfg);
  ASSERT_TRUE(site.ok()) << site.status().ToString();
  const auto t = (*site)->Transcribe(Render("Climbing the zorbex tower."), {});
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->text, "climbing the zorbex tower");
  const auto without = (*domain_)->Transcribe(Render("Climbing the zorbex tower."), {});
  EXPECT_TRUE(!without.ok() || without->text.find("zorbex") == std::string::npos);
}

TEST(PocketSphinxConfigTest, RefusesBadSettingsAndMissingModels) {
  PocketSphinxConfig cfg;
  cfg.language_model = "klingon";
  EXPECT_EQ(ValidatePocketSphinxConfig(cfg).code(), StatusCode::kInvalidArgument);
  cfg = {};
  cfg.open_vocabulary_mass = 1.5;
  EXPECT_EQ(ValidatePocketSphinxConfig(cfg).code(), StatusCode::kInvalidArgument);
  cfg = {};
  cfg.noise_suppression = "maximum";
  const Status level = ValidatePocketSphinxConfig(cfg);
  EXPECT_EQ(level.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(
      level.message().find("noise_suppression: 'maximum' is not one of off, low, moderate, high, very_high"),
      std::string::npos)
      << level.message();
  for (int prime : {-5, 501}) {
    cfg = {};
    cfg.noise_prime_ms = prime;
    EXPECT_EQ(ValidatePocketSphinxConfig(cfg).code(), StatusCode::kInvalidArgument) << prime;
  }
  cfg = {};
  cfg.model_dir = "/nonexistent";
  const Status s = ValidatePocketSphinxConfig(cfg);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("pocketsphinx-en-us"), std::string::npos);
}

TEST(PocketSphinxConfigTest, RefusesDecoderOptionsThatAreNotFlagValuePairs) {
  PocketSphinxConfig cfg;
  for (const char* bad : {"-beam", "beam 1e-60", "-lw 8 -wip"}) {
    cfg.decoder_options = bad;
    const Status s = ValidatePocketSphinxConfig(cfg);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(s.message().find("decoder_options"), std::string::npos) << s.message();
  }
  cfg.decoder_options = "-lw 8 -beam 1e-60";
  EXPECT_TRUE(ValidatePocketSphinxConfig(cfg).ok());
}

TEST_F(RecognizerTest, DecoderOptionsReachTheDecoder) {
  PocketSphinxConfig cfg;
  cfg.open_vocabulary_words = 0;
  cfg.decoder_options = "-no_such_flag 1";
  const auto unknown = MakePocketSphinxRecognizer(cfg);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("-no_such_flag"), std::string::npos);
  cfg.decoder_options = "-lw 7 -maxwpf 10";
  EXPECT_TRUE(MakePocketSphinxRecognizer(cfg).ok());
}

TEST(WordErrorsTest, CountsLikeSclite) {
  const auto e =
      CountWordErrors("I'm climbing down the vertical ladder.", "i'm climbing down the article letter");
  EXPECT_EQ(e.substitutions, 2);
  EXPECT_EQ(e.reference_words, 6);
  const auto d = CountWordErrors("stepping over the pipe", "stepping the pipe now");
  EXPECT_EQ(d.deletions, 1);
  EXPECT_EQ(d.insertions, 1);
  EXPECT_NEAR(d.rate(), 0.5, 1e-12);
  EXPECT_EQ(NormalizeSpeechText("Going down the A-frame ladder now."), "going down the a frame ladder now");
  // A dropped g is the same word; a quoted word is not a dropped g.
  EXPECT_EQ(NormalizeSpeechText("I'm goin' up, walkin' on"), "i'm going up walking on");
  EXPECT_EQ(CountWordErrors("i'm goin' up", "i'm going up").rate(), 0.0);
  EXPECT_EQ(NormalizeSpeechText("the 'cabin' door"), "the cabin door");
  EXPECT_EQ(NormalizeSpeechText("the 'main cabin' door, goin' in"), "the main cabin door going in");
  EXPECT_EQ(NormalizeSpeechText("get 'em movin'"), "get em moving");
}

}  // namespace
}  // namespace locomem::agent::speech
