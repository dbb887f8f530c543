// Word error rate of a recognised text against a reference, as sclite
// counts it: the minimum number of substitutions, deletions and insertions
// (each costing 1) over the reference's word count. Words are compared after
// SpeechWords normalisation (lower case, punctuation dropped, hyphens split).
// Pure functions, thread-safe.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace locomem::agent::speech {

struct WordErrors {
  int substitutions = 0;
  int deletions = 0;
  int insertions = 0;
  int reference_words = 0;
  [[nodiscard]] int errors() const { return substitutions + deletions + insertions; }
  /// errors / reference words (0 for an empty reference and hypothesis).
  [[nodiscard]] double rate() const;
  WordErrors& operator+=(const WordErrors& o);
};

WordErrors CountWordErrors(std::string_view reference, std::string_view hypothesis);

/// The recogniser's words of a sentence ("I'm climbing the A-frame." ->
/// "i'm climbing the a frame").
std::string NormalizeSpeechText(std::string_view sentence);

}  // namespace locomem::agent::speech
