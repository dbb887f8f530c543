// Internal: the WordNet synsets that seed the command model's concept classes.
#pragma once

#include <span>

#include "command_concepts.h"

namespace locomem::agent::local {

enum class WordClass { kNoun, kVerb };

/// One seed: WordNet 3.0 sense `sense` of `lemma` (numbered as `wn LEMMA
/// -over` prints them, most frequent first), the classes it gives, and how
/// many hypernym steps below it a word's sense may lie and still count.
struct ConceptSeed {
  const char* lemma;
  WordClass pos;
  int sense;
  ConceptSet concepts;
  int max_depth;
};

/// The seed table (wordnet_seeds.cc), documented in docs/LOCAL_BACKEND.md.
std::span<const ConceptSeed> ConceptSeeds();

}  // namespace locomem::agent::local
