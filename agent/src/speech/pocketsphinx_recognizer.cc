// PocketSphinx behind SpeechRecognizer, with the domain language model.
#include "locomem/agent/speech/pocketsphinx_recognizer.h"

#include <pocketsphinx.h>
#include <spdlog/spdlog.h>
#include <sphinxbase/err.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "arpa_model.h"
#include "command_corpus.h"
#include "noise_suppression.h"

namespace locomem::agent::speech {
namespace {

namespace fs = std::filesystem;
using internal::CorpusSentence;

// A site sentence counts as much as a built-in idiom (command_corpus.cc).
constexpr double kSitePhraseWeight = 20.0;

struct SiteWord {
  std::string word;
  std::string phones;
};

Result<std::string> ReadFile(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument(std::string(what) + ": cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) out.push_back(line);
  }
  return out;
}

Result<std::vector<CorpusSentence>> SitePhrases(const PocketSphinxConfig& cfg) {
  std::vector<CorpusSentence> out;
  if (cfg.site_phrases_file.empty()) return out;
  LOCOMEM_ASSIGN_OR_RETURN(const std::string text,
                           ReadFile(cfg.site_phrases_file, "speech.pocketsphinx.site_phrases_file"));
  for (const std::string& line : Lines(text)) out.push_back({internal::SpeechWords(line), kSitePhraseWeight});
  return out;
}

Result<std::vector<SiteWord>> SiteDictionary(const PocketSphinxConfig& cfg) {
  std::vector<SiteWord> out;
  if (cfg.site_dictionary_file.empty()) return out;
  LOCOMEM_ASSIGN_OR_RETURN(const std::string text,
                           ReadFile(cfg.site_dictionary_file, "speech.pocketsphinx.site_dictionary_file"));
  int number = 0;
  for (const std::string& line : Lines(text)) {
    ++number;
    std::istringstream in(line);
    SiteWord w;
    in >> w.word;
    std::string phone;
    while (in >> phone) w.phones += (w.phones.empty() ? "" : " ") + phone;
    if (w.phones.empty())
      return InvalidArgument("speech.pocketsphinx.site_dictionary_file: entry " + std::to_string(number) +
                             " ('" + w.word + "') has no phones (format: word PH ON EMES)");
    for (char& c : w.word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.push_back(std::move(w));
  }
  return out;
}

struct CmdLnDeleter {
  void operator()(cmd_ln_t* c) const { cmd_ln_free_r(c); }
};
struct DecoderDeleter {
  void operator()(ps_decoder_t* d) const { ps_free(d); }
};
using Decoder = std::unique_ptr<ps_decoder_t, DecoderDeleter>;

/// A temporary file that is removed when it goes out of scope.
class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    std::string pattern = (fs::temp_directory_path() / "locomem-lm-XXXXXX").string();
    const int fd = mkstemp(pattern.data());
    if (fd < 0) return;
    path_ = pattern;
    std::size_t done = 0;
    while (done < content.size()) {
      const ssize_t n = write(fd, content.data() + done, content.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    close(fd);
    ok_ = done == content.size();
  }
  ~TempFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool ok_ = false;
};

bool IsFiller(std::string_view w) {
  return w.empty() || w.front() == '<' || w.front() == '[' || w == "<sil>";
}

/// The words of the ARPA unigram section (to check the dictionary covers them).
std::set<std::string> ArpaWords(const std::string& arpa) {
  std::set<std::string> out;
  const auto start = arpa.find("\\1-grams:\n");
  const auto end = arpa.find("\\2-grams:");
  std::istringstream in(arpa.substr(start + 10, end - start - 10));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string logp, word;
    if (f >> logp >> word && !IsFiller(word)) out.insert(word);
  }
  return out;
}

class PocketSphinxRecognizer final : public SpeechRecognizer {
 public:
  PocketSphinxRecognizer(std::vector<Decoder> decoders, internal::NoiseSuppressionLevel noise_suppression,
                         int noise_prime_ms)
      : noise_suppression_(noise_suppression), noise_prime_ms_(noise_prime_ms), idle_(std::move(decoders)) {}

  [[nodiscard]] std::string_view name() const override { return "pocketsphinx"; }

  Result<Transcript> Transcribe(const Audio& audio, const RecognizeOptions& options) override {
    if (audio.sample_rate != kRecognizerRate || audio.samples.empty())
      return InvalidArgument("audio: the recogniser needs 16 kHz samples (decode with DecodeAudio)");
    using Clock = std::chrono::steady_clock;
    if (options.deadline && Clock::now() >= *options.deadline)
      return DeadlineExceeded("speech recognition: the deadline passed before recognition began");
    // Suppressed before a decoder is taken: the decoders are the scarce part.
    const auto suppress_start = Clock::now();
    std::vector<std::int16_t> suppressed;
    const std::vector<std::int16_t>* samples = &audio.samples;
    if (noise_suppression_ != internal::NoiseSuppressionLevel::kOff) {
      LOCOMEM_ASSIGN_OR_RETURN(suppressed, internal::SuppressNoise(audio.samples, audio.sample_rate,
                                                                   noise_suppression_, noise_prime_ms_));
      samples = &suppressed;
    }
    const auto suppress_time = Clock::now() - suppress_start;
    Decoder decoder;
    {
      std::unique_lock lock(mu_);
      const auto ready = [this] { return !idle_.empty(); };
      if (options.deadline) {
        if (!cv_.wait_until(lock, *options.deadline, ready))
          return DeadlineExceeded("speech recognition: no decoder became free before the deadline");
      } else {
        cv_.wait(lock, ready);
      }
      decoder = std::move(idle_.back());
      idle_.pop_back();
    }
    // Time spent waiting for a decoder is not recognition time.
    const auto recognise_start = Clock::now();
    auto result = Decode(decoder.get(), *samples, audio.seconds());
    const auto recognise_time = Clock::now() - recognise_start;
    {
      std::lock_guard lock(mu_);
      idle_.push_back(std::move(decoder));
    }
    cv_.notify_one();
    if (result.ok()) {
      result->decode_ms = std::chrono::duration<double, std::milli>(suppress_time + recognise_time).count();
      result->audio_seconds = audio.seconds();
    }
    return result;
  }

 private:
  static Result<Transcript> Decode(ps_decoder_t* ps, const std::vector<std::int16_t>& samples,
                                   double seconds) {
    // Every utterance is a stream of its own: the front end's noise estimate
    // is reset instead of carried over from whatever this decoder heard last
    // (another worker's utterance). With the model's batch CMN (feat.params)
    // nothing else carries over, so an utterance is heard the same way
    // whichever decoder takes it and whatever came before.
    if (ps_start_stream(ps) < 0) return Internal("speech recognition: the decoder could not start a stream");
    if (ps_start_utt(ps) < 0) return Internal("speech recognition: the decoder could not start an utterance");
    ps_process_raw(ps, samples.data(), samples.size(), FALSE, TRUE);
    ps_end_utt(ps);
    std::int32_t score = 0;
    const char* hyp = ps_get_hyp(ps, &score);
    Transcript t;
    t.recognizer = "pocketsphinx";
    if (hyp != nullptr) t.text = hyp;
    if (t.text.find_first_not_of(' ') == std::string::npos)
      return InvalidArgument("audio: no words were recognised in " + std::to_string(seconds).substr(0, 4) +
                             " s of audio");
    // Word posteriors from the lattice (ps_get_prob runs the forward-backward pass).
    ps_get_prob(ps);
    logmath_t* lmath = ps_get_logmath(ps);
    double sum = 0.0;
    int words = 0;
    for (ps_seg_t* seg = ps_seg_iter(ps); seg != nullptr; seg = ps_seg_next(seg)) {
      const char* w = ps_seg_word(seg);
      if (w == nullptr || IsFiller(w)) continue;
      std::int32_t ascr = 0, lscr = 0, lback = 0;
      const std::int32_t post = ps_seg_prob(seg, &ascr, &lscr, &lback);
      sum += std::clamp(logmath_exp(lmath, post), 0.0, 1.0);
      ++words;
    }
    t.confidence = words > 0 ? sum / words : 0.0;
    return t;
  }

  const internal::NoiseSuppressionLevel noise_suppression_;
  const int noise_prime_ms_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Decoder> idle_;
};

using Flags = std::vector<std::pair<std::string, std::string>>;

/// "-flag value ..." as pairs; INVALID_ARGUMENT when it is not such a list.
Result<Flags> ParseDecoderOptions(const std::string& text) {
  Flags out;
  std::istringstream in(text);
  std::string flag;
  while (in >> flag) {
    std::string value;
    if (flag.size() < 2 || flag.front() != '-' || !(in >> value))
      return InvalidArgument("speech.pocketsphinx.decoder_options: expected '-flag value' pairs, got '" +
                             text + "'");
    out.emplace_back(flag, value);
  }
  return out;
}

/// `base` with every flag of `over` set to its value there.
Flags Overlay(Flags base, const Flags& over) {
  // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
  for (const auto& entry : over) {
    const auto it =
        std::find_if(base.begin(), base.end(), [&](const auto& f) { return f.first == entry.first; });
    if (it != base.end()) {
      it->second = entry.second;
    } else {
      base.push_back(entry);
    }
  }
  return base;
}

Result<Decoder> MakeDecoder(const PocketSphinxConfig& cfg, const std::string* arpa_path,
                            const std::vector<SiteWord>& site_words, const std::set<std::string>& required) {
  const std::string hmm = (fs::path(cfg.model_dir) / "en-us").string();
  const std::string dict = (fs::path(cfg.model_dir) / "cmudict-en-us.dict").string();
  const std::string generic = (fs::path(cfg.model_dir) / "en-us.lm.bin").string();
  LOCOMEM_ASSIGN_OR_RETURN(const Flags options, ParseDecoderOptions(cfg.decoder_options));
  const Flags flags = Overlay(
      Overlay({{"-hmm", hmm}, {"-dict", dict}, {"-logfn", "/dev/null"}}, DefaultDecoderOptions()), options);
  std::vector<char*> argv{const_cast<char*>("pocketsphinx")};  // argv[0] is skipped by the parser
  for (const auto& [flag, value] : flags) {
    argv.push_back(const_cast<char*>(flag.c_str()));
    argv.push_back(const_cast<char*>(value.c_str()));
  }
  std::unique_ptr<cmd_ln_t, CmdLnDeleter> config(
      cmd_ln_parse_r(nullptr, ps_args(), static_cast<std::int32_t>(argv.size()), argv.data(), TRUE));
  if (!config)
    return InvalidArgument("speech.pocketsphinx.decoder_options: PocketSphinx rejected '" +
                           cfg.decoder_options + "' (an unknown flag or a bad value)");
  Decoder ps(ps_init(config.get()));
  if (!ps)
    return FailedPrecondition("speech recognition: PocketSphinx could not load the models in " +
                              cfg.model_dir);
  for (const auto& [word, phones] : internal::CorpusPronunciations()) {
    const std::string w(word), p(phones);
    if (ps_add_word(ps.get(), w.c_str(), p.c_str(), FALSE) < 0)
      return Internal("speech recognition: the built-in pronunciation of '" + w + "' was refused");
  }
  for (const SiteWord& w : site_words) {
    if (ps_add_word(ps.get(), w.word.c_str(), w.phones.c_str(), FALSE) < 0)
      return InvalidArgument("speech.pocketsphinx.site_dictionary_file: '" + w.word +
                             "' has unknown phones '" + w.phones + "'");
  }
  std::string missing;
  for (const std::string& w : required) {
    char* phones = ps_lookup_word(ps.get(), w.c_str());
    if (phones == nullptr) missing += (missing.empty() ? "" : ", ") + w;
    std::free(phones);
  }
  if (!missing.empty())
    return InvalidArgument("speech.pocketsphinx.site_phrases_file: no pronunciation for: " + missing +
                           " (add them to speech.pocketsphinx.site_dictionary_file)");
  if (arpa_path == nullptr) {
    if (ps_set_lm_file(ps.get(), "generic", generic.c_str()) < 0 || ps_set_search(ps.get(), "generic") < 0)
      return FailedPrecondition("speech recognition: cannot load the generic model " + generic);
    return ps;
  }
  if (ps_set_lm_file(ps.get(), "domain", arpa_path->c_str()) < 0 || ps_set_search(ps.get(), "domain") < 0)
    return Internal("speech recognition: cannot load the domain language model");
  return ps;
}

struct LmathDeleter {
  void operator()(logmath_t* l) const { logmath_free(l); }
};
struct NgramDeleter {
  void operator()(ngram_model_t* m) const { ngram_model_free(m); }
};

/// The `n` most probable words of the generic model that are plain words
/// (letters and apostrophes), with their probabilities.
Result<std::vector<std::pair<std::string, double>>> OpenVocabulary(const PocketSphinxConfig& cfg) {
  std::vector<std::pair<std::string, double>> words;
  if (cfg.open_vocabulary_words == 0) return words;
  // sphinxbase logs to stderr process-wide (ps_init's -logfn redirects it
  // only once a decoder exists); this read comes first.
  err_set_logfp(nullptr);
  const std::string path = (fs::path(cfg.model_dir) / "en-us.lm.bin").string();
  std::unique_ptr<logmath_t, LmathDeleter> lmath(logmath_init(1.0001, 0, 0));
  std::unique_ptr<ngram_model_t, NgramDeleter> lm(
      ngram_model_read(nullptr, path.c_str(), NGRAM_AUTO, lmath.get()));
  if (!lm) return FailedPrecondition("speech recognition: cannot read the generic model " + path);
  const std::int32_t size = ngram_model_get_size(lm.get());
  for (std::int32_t wid = 0; wid < size; ++wid) {
    const char* w = ngram_word(lm.get(), wid);
    if (w == nullptr) continue;
    const std::string word(w);
    if (word.find_first_not_of("abcdefghijklmnopqrstuvwxyz'") != std::string::npos) continue;
    const char* const words_of[1] = {w};
    words.emplace_back(word, logmath_exp(lmath.get(), ngram_prob(lm.get(), words_of, 1)));
  }
  const auto n = std::min(words.size(), static_cast<std::size_t>(cfg.open_vocabulary_words));
  std::partial_sort(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(n), words.end(),
                    [](const auto& a, const auto& b) { return a.second > b.second; });
  words.resize(n);
  return words;
}

}  // namespace

// Measured on flite renderings of the development commands (docs/SPEECH.md,
// "Decoder settings"): capping the active HMMs and words per frame, a 10-frame
// phone-loop lookahead and no second flat-lexicon pass cut recognition time
// by a third and hear as well as the stock search; scoring the acoustic model
// on every other frame (-ds 2, the search still runs on every frame) cuts
// another third; the WER is unchanged at 20 dB SNR and 0.004 higher on clean
// audio.
const std::vector<std::pair<std::string, std::string>>& DefaultDecoderOptions() {
  static const Flags flags = {
      {"-maxwpf", "10"}, {"-maxhmmpf", "10000"}, {"-pl_window", "10"}, {"-fwdflat", "no"}, {"-ds", "2"}};
  return flags;
}

int ResolvedDecoderCount(const PocketSphinxConfig& cfg) {
  if (cfg.decoders > 0) return cfg.decoders;
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 16);
}

Status ValidatePocketSphinxConfig(const PocketSphinxConfig& cfg) {
  if (cfg.language_model != "domain" && cfg.language_model != "generic")
    return InvalidArgument("speech.pocketsphinx.language_model must be domain or generic");
  if (cfg.open_vocabulary_words < 0 || cfg.open_vocabulary_words > 200000)
    return InvalidArgument("speech.pocketsphinx.open_vocabulary_words must be in [0, 200000]");
  if (!(cfg.open_vocabulary_mass > 0.0 && cfg.open_vocabulary_mass < 1.0))
    return InvalidArgument("speech.pocketsphinx.open_vocabulary_mass must be in (0, 1)");
  if (cfg.decoders < 0 || cfg.decoders > 16)
    return InvalidArgument("speech.pocketsphinx.decoders must be in [0, 16] (0 = one per core)");
  LOCOMEM_RETURN_IF_ERROR(ParseDecoderOptions(cfg.decoder_options).status());
  LOCOMEM_RETURN_IF_ERROR(internal::ParseNoiseSuppressionLevel(cfg.noise_suppression).status());
  if (cfg.noise_prime_ms < 0 || cfg.noise_prime_ms > 500)
    return InvalidArgument("speech.pocketsphinx.noise_prime_ms must be in [0, 500]");
  for (const char* f : {"en-us/mdef", "cmudict-en-us.dict", "en-us.lm.bin"}) {
    if (!fs::exists(fs::path(cfg.model_dir) / f))
      return FailedPrecondition("speech recognition: " + (fs::path(cfg.model_dir) / f).string() +
                                " is missing (install the Debian package pocketsphinx-en-us)");
  }
  return Status::Ok();
}

Result<std::string> DomainLanguageModelArpa(const PocketSphinxConfig& cfg) {
  std::vector<CorpusSentence> corpus = internal::CommandCorpus();
  LOCOMEM_ASSIGN_OR_RETURN(std::vector<CorpusSentence> site, SitePhrases(cfg));
  corpus.insert(corpus.end(), site.begin(), site.end());
  internal::ArpaOptions options;
  LOCOMEM_ASSIGN_OR_RETURN(options.open_vocabulary, OpenVocabulary(cfg));
  options.open_mass = cfg.open_vocabulary_mass;
  return internal::BuildArpa(corpus, options);
}

Result<std::shared_ptr<SpeechRecognizer>> MakePocketSphinxRecognizer(const PocketSphinxConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(ValidatePocketSphinxConfig(cfg));
  LOCOMEM_ASSIGN_OR_RETURN(const std::vector<SiteWord> site_words, SiteDictionary(cfg));
  std::optional<TempFile> arpa;
  std::set<std::string> required;
  if (cfg.language_model == "domain") {
    LOCOMEM_ASSIGN_OR_RETURN(const std::string text, DomainLanguageModelArpa(cfg));
    arpa.emplace(text);
    if (!arpa->ok()) return Internal("speech recognition: cannot write the domain model to a temporary file");
    LOCOMEM_ASSIGN_OR_RETURN(const std::vector<CorpusSentence> site, SitePhrases(cfg));
    for (const CorpusSentence& s : site) required.insert(s.words.begin(), s.words.end());
  }
  const int decoder_count = ResolvedDecoderCount(cfg);
  std::vector<Decoder> decoders;
  for (int i = 0; i < decoder_count; ++i) {
    LOCOMEM_ASSIGN_OR_RETURN(Decoder d,
                             MakeDecoder(cfg, arpa ? &arpa->path() : nullptr, site_words, required));
    decoders.push_back(std::move(d));
  }
  if (arpa) {
    // A built-in word the dictionary lacks cannot be heard; it is not fatal.
    std::ifstream in(arpa->path());
    std::stringstream text;
    text << in.rdbuf();
    for (const std::string& w : ArpaWords(text.str())) {
      char* phones = ps_lookup_word(decoders.front().get(), w.c_str());
      if (phones == nullptr) spdlog::warn("speech recognition: no pronunciation for corpus word '{}'", w);
      std::free(phones);
    }
  }
  spdlog::info("speech recognition: PocketSphinx ready ({} model, {} decoder(s))", cfg.language_model,
               decoder_count);
  LOCOMEM_ASSIGN_OR_RETURN(const internal::NoiseSuppressionLevel level,
                           internal::ParseNoiseSuppressionLevel(cfg.noise_suppression));
  return std::shared_ptr<SpeechRecognizer>(
      std::make_shared<PocketSphinxRecognizer>(std::move(decoders), level, cfg.noise_prime_ms));
}

}  // namespace locomem::agent::speech
