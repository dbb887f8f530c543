// Internal: the phrase table of construction-site idioms.
//
// Multi-word expressions that WordNet lacks or misreads ("get up", "take a
// seat", "duck under", "cat ladder", "mind my head", "over to the office")
// and site words whose everyday WordNet sense is the wrong one ("grating",
// "pallet", "rungs"). Written from general knowledge of how workers talk,
// never from a recording. A phrase's words are base forms; a command word
// matches when it or one of its lemmas equals the phrase word ("getting up",
// "got up" match "get up"). The longest phrase starting at a word wins, and a
// phrase decides the classes of all its words (WordNet is not asked).
//
// Sites add their own phrases (docs/LOCAL_BACKEND.md, "Site phrases") in a
// text file, one per line: `words = class[, class...]`, '#' starts a comment,
// class names as ConceptName prints them; they take precedence over these.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "command_concepts.h"
#include "locomem/status.h"

namespace locomem::agent::local {

struct Phrase {
  /// Lower-case base forms, e.g. {"take", "a", "seat"}.
  std::vector<std::string> words;
  ConceptSet concepts;
};

/// The built-in table (construction_phrases.cc).
const std::vector<Phrase>& ConstructionPhrases();

/// Parses a site's phrase file. InvalidArgument names the line of an entry
/// without '=', without words, or with an unknown class.
Result<std::vector<Phrase>> ParsePhrases(std::string_view text);

}  // namespace locomem::agent::local
