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

#include "locomem/agent/speech/pocketsphinx_config.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/status.h"

namespace locomem::agent::speech {

/// The decoder flags locomem sets over PocketSphinx's own defaults (search
/// beams, language weight, front end), as "-flag value" pairs.
const std::vector<std::pair<std::string, std::string>>& DefaultDecoderOptions();

Result<std::shared_ptr<SpeechRecognizer>> MakePocketSphinxRecognizer(const PocketSphinxConfig& cfg);

/// The domain model's ARPA text for a config (what MakePocketSphinxRecognizer
/// loads; for inspection and tests).
Result<std::string> DomainLanguageModelArpa(const PocketSphinxConfig& cfg);

}  // namespace locomem::agent::speech
