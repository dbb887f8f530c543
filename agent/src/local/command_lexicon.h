// Internal: the words of a command mapped to concept classes.
//
// In order, for each position of the token sequence:
//   1. the longest phrase of the site's table, then of the built-in
//      construction table (construction_phrases.h), decides its words;
//   2. a word of grammar (directions, particles, pronouns, negators, tense
//      markers, determiners: closed classes, listed in command_lexicon.cc)
//      takes its listed classes;
//   3. two content words that WordNet knows as one noun ("crawl space",
//      "fire escape") are read together;
//   4. any other word is classified through WordNet (wordnet_classifier.h),
//      read as a noun after a determiner ("the steps"), as a verb after a
//      subject, auxiliary or "to", or as an "-ing"/"-ed" form ("stepping"),
//      as both otherwise.
#pragma once

#include <string>
#include <vector>

#include "command_concepts.h"
#include "construction_phrases.h"
#include "wordnet_classifier.h"

namespace locomem::agent::local {

/// One word or phrase of a command with its classes.
struct CommandUnit {
  std::string text;  ///< as said (lower case), e.g. "take a seat"
  ConceptSet concepts;
  bool plural = false;        ///< a plural noun ("crates")
  bool from_wordnet = false;  ///< the classes came from WordNet
};

class CommandLexicon {
 public:
  struct Options {
    WordNetClassifier::Options wordnet;
    /// A site's phrases; they take precedence over the built-in table.
    std::vector<Phrase> site_phrases;
  };

  CommandLexicon();
  explicit CommandLexicon(Options options);

  /// Classifies the tokens of a command (lower case, contractions expanded).
  /// Thread-safe.
  [[nodiscard]] std::vector<CommandUnit> Annotate(const std::vector<std::string>& tokens) const;

  [[nodiscard]] const WordNetClassifier& wordnet() const { return wordnet_; }

 private:
  CommandUnit ContentWord(const std::vector<std::string>& tokens, const WordConcepts& info, std::size_t i,
                          const std::vector<CommandUnit>& before) const;

  WordNetClassifier wordnet_;
  std::vector<Phrase> site_phrases_;
};

}  // namespace locomem::agent::local
