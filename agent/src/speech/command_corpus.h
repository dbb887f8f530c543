// Internal: the text the domain language model is estimated from.
//
// Site commands are short and formulaic: an optional opener ("okay", "I'm
// going to"), a movement verb, a direction and a thing or a place ("climbing
// down the fixed ladder", "stepping over this pipe", "walking over to the
// office"), or a posture idiom ("taking a seat", "back to work"). The corpus
// expands such frames from word lists written for this project from general
// knowledge of how workers talk, and adds the local backend's construction
// phrases (local/construction_idioms.h). It is never built from a recording's
// sentences. A site adds its own sentences (PocketSphinxConfig::site_phrases).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace locomem::agent::speech::internal {

/// One sentence of the corpus, as words (lower case), with its weight.
struct CorpusSentence {
  std::vector<std::string> words;
  double weight = 1.0;
};

/// Pronunciations (CMU phones) of corpus words missing from the CMU dictionary.
const std::vector<std::pair<std::string_view, std::string_view>>& CorpusPronunciations();

/// The built-in corpus (deterministic; tens of thousands of sentences).
std::vector<CorpusSentence> CommandCorpus();

/// Splits a sentence into recogniser words: lower case, letters, digits and
/// apostrophes kept ("i'm"), hyphens and other punctuation separate words
/// ("a-frame" -> "a", "frame"), a dropped g restored ("goin'" -> "going").
std::vector<std::string> SpeechWords(std::string_view sentence);

}  // namespace locomem::agent::speech::internal
