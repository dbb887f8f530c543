// The embedded offline recogniser: CMU PocketSphinx (Debian
// libpocketsphinx3, acoustic model pocketsphinx-en-us) with a domain language
// model of site commands.
//
// The domain model is a trigram model estimated at start-up from the
// project's own command corpus (agent/src/speech/command_corpus.cc: frames
// such as "<opener> <verb> <direction> <determiner> <thing>" expanded from
// word lists, plus the local backend's construction phrases) and a site's
// sentences. The most frequent words of the generic English model join it as
// an open vocabulary (unigrams with a small share of the probability), so a
// word outside the corpus can still be heard while the search stays small. Confidence is the mean posterior
// probability of the words heard (from the decoder's word lattice). Site
// noise is suppressed before recognition (WebRTC's noise suppressor), and each
// utterance is heard on its own: the front end's noise estimate starts afresh.
//
// The models are loaded once, when the recogniser is made; a process makes
// one recogniser and shares it. Decoders are not reentrant: `decoders`
// instances are kept (each holds its own copy of the models) and a call
// waits for a free one. Thread-safe.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

struct PocketSphinxConfig {
  /// Directory of pocketsphinx-en-us: acoustic model `en-us/`, dictionary
  /// `cmudict-en-us.dict`, generic model `en-us.lm.bin`.
  std::string model_dir = "/usr/share/pocketsphinx/model/en-us";
  /// "domain" (site commands + generic English) or "generic" (English only).
  std::string language_model = "domain";
  /// Everyday words of the generic English model (its most probable
  /// unigrams) that the domain model may also hear, and their share of the
  /// unigram probability.
  int open_vocabulary_words = 2000;
  double open_vocabulary_mass = 0.05;
  /// A site's command sentences, one per line ('#' starts a comment); they
  /// join the corpus with the weight of a built-in idiom.
  std::string site_phrases_file;
  /// Pronunciations of a site's words missing from the CMU dictionary, one
  /// per line in its format: `word PH ON EMES` (e.g. `hilti HH IH L T IY`).
  std::string site_dictionary_file;
  /// Parallel decoders (each loads the models once); 0 = one per core (at most 16).
  int decoders = 0;
  /// Noise suppression before recognition (WebRTC's suppressor): "off",
  /// "low", "moderate", "high" or "very_high".
  std::string noise_suppression = "high";
  /// Leading milliseconds (0-500, whole 10 ms frames, at most a quarter of
  /// the utterance) run through the suppressor once to warm its noise
  /// estimate before the utterance is processed (0: start cold).
  int noise_prime_ms = 120;
  /// PocketSphinx decoder flags ("-flag value ..."), applied over locomem's
  /// tuned defaults (DefaultDecoderOptions); e.g. "-beam 1e-60 -lw 8".
  std::string decoder_options;
};

/// The decoder flags locomem sets over PocketSphinx's own defaults (search
/// beams, language weight, front end), as "-flag value" pairs.
const std::vector<std::pair<std::string, std::string>>& DefaultDecoderOptions();

/// INVALID_ARGUMENT for out-of-range settings, a site word missing from the
/// dictionaries, or an unreadable site file; FAILED_PRECONDITION when the
/// model files are not installed.
Status ValidatePocketSphinxConfig(const PocketSphinxConfig& cfg);
/// The decoders a recogniser of `cfg` runs: `decoders`, or one per core for 0.
int ResolvedDecoderCount(const PocketSphinxConfig& cfg);
Result<std::shared_ptr<SpeechRecognizer>> MakePocketSphinxRecognizer(const PocketSphinxConfig& cfg);

/// The domain model's ARPA text for a config (what MakePocketSphinxRecognizer
/// loads; for inspection and tests).
Result<std::string> DomainLanguageModelArpa(const PocketSphinxConfig& cfg);

}  // namespace locomem::agent::speech
