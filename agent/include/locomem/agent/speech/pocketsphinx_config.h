// The embedded recogniser's settings (`agent.speech.pocketsphinx`), beside
// pocketsphinx_recognizer.h so that the config reader needs the settings only.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem::agent::speech {

/// CMU PocketSphinx with the domain language model (pocketsphinx_recognizer.h).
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

/// INVALID_ARGUMENT for out-of-range settings, a site word missing from the
/// dictionaries, or an unreadable site file; FAILED_PRECONDITION when the
/// model files are not installed.
Status ValidatePocketSphinxConfig(const PocketSphinxConfig& cfg);
/// The decoders a recogniser of `cfg` runs: `decoders`, or one per core for 0.
int ResolvedDecoderCount(const PocketSphinxConfig& cfg);
}  // namespace locomem::agent::speech
