#include "locomem/agent/speech/word_errors.h"

#include <algorithm>

#include "command_corpus.h"

namespace locomem::agent::speech {

double WordErrors::rate() const {
  if (reference_words == 0) return errors() == 0 ? 0.0 : 1.0;
  return static_cast<double>(errors()) / reference_words;
}

WordErrors& WordErrors::operator+=(const WordErrors& o) {
  substitutions += o.substitutions;
  deletions += o.deletions;
  insertions += o.insertions;
  reference_words += o.reference_words;
  return *this;
}

WordErrors CountWordErrors(std::string_view reference, std::string_view hypothesis) {
  const auto ref = internal::SpeechWords(reference);
  const auto hyp = internal::SpeechWords(hypothesis);
  const std::size_t n = ref.size(), m = hyp.size();
  // Edit distance; each cell keeps its (sub, del, ins) split. Ties prefer a
  // substitution, as sclite's alignment does.
  struct Cell {
    int cost, sub, del, ins;
  };
  std::vector<std::vector<Cell>> d(n + 1, std::vector<Cell>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = {static_cast<int>(i), 0, static_cast<int>(i), 0};
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = {static_cast<int>(j), 0, 0, static_cast<int>(j)};
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const bool same = ref[i - 1] == hyp[j - 1];
      Cell diag = d[i - 1][j - 1];
      diag.cost += same ? 0 : 1;
      diag.sub += same ? 0 : 1;
      Cell del = d[i - 1][j];
      ++del.cost;
      ++del.del;
      Cell ins = d[i][j - 1];
      ++ins.cost;
      ++ins.ins;
      Cell best = diag;
      if (del.cost < best.cost) best = del;
      if (ins.cost < best.cost) best = ins;
      d[i][j] = best;
    }
  }
  const Cell& c = d[n][m];
  return {c.sub, c.del, c.ins, static_cast<int>(n)};
}

std::string NormalizeSpeechText(std::string_view sentence) {
  std::string out;
  for (const std::string& w : internal::SpeechWords(sentence)) out += (out.empty() ? "" : " ") + w;
  return out;
}

}  // namespace locomem::agent::speech
