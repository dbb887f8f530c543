// Internal: the concept classes of single content words, read from WordNet.
//
// Each concept class is seeded with a few WordNet synsets (wordnet_seeds.cc).
// A word is lemmatised (WordNet's morphology: "clambering" -> "clamber",
// "crates" -> "crate") and its senses, most frequent first, are followed up
// their hypernym chains ("clamber" -> "climb"; "carton" -> "box"; "hose" ->
// "tube"); a sense that reaches a seed gives the word that seed's classes.
// A noun sense also counts when it is part of a seed ("rung" is part of a
// "ladder", "stair" part of a "stairway").
//
// Without the WordNet database (wninit() fails: the package is missing or
// WNSEARCHDIR names no database) the classifier knows only the seeds' own
// lemmas, found with a small suffix-stripping lemmatiser; available() says
// which, and the failure is logged once per process.
//
// Thread safety: Classify may be called concurrently. WordNet's C library
// keeps global state (open files, static search buffers), so every call into
// it is serialised through one process-wide mutex; the result of each
// distinct word is cached in this object, so a word costs one WordNet lookup
// per classifier.
#pragma once

#include <cstddef>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "command_concepts.h"

namespace locomem::agent::local {

/// The classes of one word, read as a verb and as a noun.
struct WordConcepts {
  ConceptSet as_verb;
  ConceptSet as_noun;
  /// The noun reading is a plural ("crates", "pipes").
  bool plural_noun = false;
  /// Base forms other than the word itself ("got" -> "get", "crates" ->
  /// "crate"), whether or not they reach a seed; phrases match on them.
  std::vector<std::string> lemmas;
  [[nodiscard]] bool Empty() const { return as_verb.Empty() && as_noun.Empty(); }
};

class WordNetClassifier {
 public:
  struct Options {
    /// When false WordNet is not opened: seed lemmas only (for tests and for
    /// measuring what WordNet adds).
    bool use_wordnet = true;
    /// Distinct words kept in the cache; beyond it words are still classified
    /// but not remembered (bounds memory under arbitrary input).
    std::size_t cache_capacity = 20000;
  };

  /// Opens the WordNet database and resolves the seed synsets. Never fails:
  /// without a database the classifier falls back to the seed lemmas.
  WordNetClassifier();
  explicit WordNetClassifier(const Options& options);

  /// True when the WordNet database is open and the seeds resolved.
  [[nodiscard]] bool available() const { return available_; }
  /// Number of seeds resolved to a synset (0 without WordNet).
  [[nodiscard]] std::size_t resolved_seeds() const { return seeds_.size(); }

  /// Classes of a lower-case word (letters, digits, '-' and '\''); empty for
  /// words that reach no seed and for words longer than 40 characters.
  [[nodiscard]] WordConcepts Classify(std::string_view word) const;
  /// Classes of a noun compound ("crawl space", "fire escape") when WordNet
  /// has it as one entry; empty otherwise (and always without WordNet).
  [[nodiscard]] ConceptSet ClassifyCompound(std::string_view first, std::string_view second) const;

  /// Distinct words looked up in WordNet so far (cache misses).
  [[nodiscard]] std::size_t lookups() const;

 private:
  struct SeedHit {
    ConceptSet concepts;
    int max_depth = 0;
  };
  WordConcepts LookUp(const std::string& word) const;
  ConceptSet ClassifyPos(const std::vector<std::string>& lemmas, const std::string& word, int pos,
                         bool* plural) const;
  /// The hypernyms (and, for nouns, wholes) of a synset; read once. Caller
  /// holds the library mutex.
  const std::vector<long>& Parents(int pos, long offset) const;
  WordConcepts FromSeedLemmas(const std::string& word) const;

  bool available_ = false;
  /// (part of speech, synset offset) -> seed, for WordNet lookups.
  std::unordered_map<long long, SeedHit> seeds_;
  /// Seed lemma -> classes by part of speech, for the fallback.
  std::unordered_map<std::string, WordConcepts> seed_lemmas_;
  std::size_t cache_capacity_;

  mutable std::shared_mutex cache_mu_;
  mutable std::unordered_map<std::string, WordConcepts> cache_;
  mutable std::unordered_map<std::string, ConceptSet> compound_cache_;
  mutable std::size_t lookups_ = 0;
  /// (pos, offset) -> parents; guarded by the library mutex.
  mutable std::unordered_map<long long, std::vector<long>> parents_;
};

}  // namespace locomem::agent::local
