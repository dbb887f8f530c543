// Internal: a trigram language model in ARPA text form, estimated from a
// weighted corpus.
//
// Estimation: relative frequencies of the (weighted) counts with a fixed
// share of each history's mass kept for the lower order (Katz-style backoff
// weights, so the file is a proper backoff model): a word sequence the corpus
// never shows stays possible. Unigrams are interpolated with a uniform
// distribution over the vocabulary, and with an open vocabulary of everyday
// words (unigrams only) so that a word outside the corpus can be heard. Weights make the fractional counts of
// CorpusSentence meaningful (Good-Turing discounts need integer counts).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "command_corpus.h"

namespace locomem::agent::speech::internal {

struct ArpaOptions {
  double unigram_uniform = 0.02;  ///< share of the unigram mass spread uniformly
  double bigram_backoff = 0.03;   ///< share of a one-word history's mass left to unigrams
  double trigram_backoff = 0.08;  ///< share of a two-word history's mass left to bigrams
  /// Words that may be heard outside the corpus, with their relative
  /// frequencies (any scale): unigrams sharing `open_mass` of the unigram mass.
  std::vector<std::pair<std::string, double>> open_vocabulary;
  double open_mass = 0.05;
};

/// The ARPA text ("\data\" ... "\end\") of the corpus; <s> and </s> are added.
std::string BuildArpa(const std::vector<CorpusSentence>& corpus, const ArpaOptions& options = {});

}  // namespace locomem::agent::speech::internal
