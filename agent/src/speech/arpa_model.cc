#include "arpa_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <unordered_map>

namespace locomem::agent::speech::internal {
namespace {

using Key = std::vector<std::string>;

struct Counts {
  std::map<std::string, double> uni;
  std::map<Key, std::map<std::string, double>> bi;   // history (1 word) -> next -> weight
  std::map<Key, std::map<std::string, double>> tri;  // history (2 words) -> next -> weight
};

Counts Count(const std::vector<CorpusSentence>& corpus) {
  Counts c;
  for (const CorpusSentence& s : corpus) {
    std::vector<std::string> w = {"<s>"};
    w.insert(w.end(), s.words.begin(), s.words.end());
    w.emplace_back("</s>");
    for (std::size_t i = 1; i < w.size(); ++i) {
      c.uni[w[i]] += s.weight;
      c.bi[{w[i - 1]}][w[i]] += s.weight;
      if (i >= 2) c.tri[{w[i - 2], w[i - 1]}][w[i]] += s.weight;
    }
  }
  return c;
}

double Total(const std::map<std::string, double>& m) {
  double t = 0;
  for (const auto& [w, v] : m) t += v;
  return t;
}

std::string Log10(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", p > 0 ? std::log10(p) : -99.0);
  return buf;
}

std::string Joined(const Key& k, const std::string& w) {
  std::string out;
  for (const auto& x : k) out += x + " ";
  return out + w;
}

}  // namespace

std::string BuildArpa(const std::vector<CorpusSentence>& corpus, const ArpaOptions& o) {
  const Counts c = Count(corpus);
  // Unigrams (every word but <s>, which is only a history).
  std::map<std::string, double> p1;
  const double uni_total = Total(c.uni);
  const double vocab = static_cast<double>(c.uni.size());
  const double open_total = [&] {
    double t = 0;
    for (const auto& [w, f] : o.open_vocabulary) t += f;
    return t;
  }();
  const double closed = open_total > 0 ? 1 - o.open_mass : 1.0;
  for (const auto& [w, v] : c.uni)
    p1[w] = closed * ((1 - o.unigram_uniform) * v / uni_total + o.unigram_uniform / vocab);
  if (open_total > 0) {
    for (const auto& [w, f] : o.open_vocabulary) {
      if (w == "<s>" || w == "</s>") continue;
      p1[w] += o.open_mass * f / open_total;
    }
  }

  // Bigrams and their histories' backoff weights.
  std::map<Key, double> p2;  // {v, w}
  std::map<std::string, double> bow1;
  for (const auto& [h, next] : c.bi) {
    const double total = Total(next);
    double lower = 0;
    for (const auto& [w, v] : next) {
      p2[{h[0], w}] = (1 - o.bigram_backoff) * v / total;
      lower += p1[w];
    }
    bow1[h[0]] = o.bigram_backoff / std::max(1e-9, 1 - lower);
  }
  // Trigrams: every trigram's last two words are a seen bigram, so the
  // lower-order probability is p2.
  std::map<Key, double> p3;
  std::map<Key, double> bow2;
  for (const auto& [h, next] : c.tri) {
    const double total = Total(next);
    double lower = 0;
    for (const auto& [w, v] : next) {
      p3[{h[0], h[1], w}] = (1 - o.trigram_backoff) * v / total;
      lower += p2[{h[1], w}];
    }
    bow2[h] = o.trigram_backoff / std::max(1e-9, 1 - lower);
  }

  std::string out = "\\data\\\n";
  out += "ngram 1=" + std::to_string(p1.size() + 1) + "\n";
  out += "ngram 2=" + std::to_string(p2.size()) + "\n";
  out += "ngram 3=" + std::to_string(p3.size()) + "\n\n\\1-grams:\n";
  out += "-99.000000 <s> " + Log10(bow1.contains("<s>") ? bow1["<s>"] : 1.0) + "\n";
  for (const auto& [w, p] : p1) {
    out += Log10(p) + " " + w;
    if (const auto b = bow1.find(w); b != bow1.end()) out += " " + Log10(b->second);
    out += "\n";
  }
  out += "\n\\2-grams:\n";
  for (const auto& [k, p] : p2) {
    out += Log10(p) + " " + k[0] + " " + k[1];
    if (const auto b = bow2.find(k); b != bow2.end()) out += " " + Log10(b->second);
    out += "\n";
  }
  out += "\n\\3-grams:\n";
  for (const auto& [k, p] : p3) out += Log10(p) + " " + Joined({k[0], k[1]}, k[2]) + "\n";
  out += "\n\\end\\\n";
  return out;
}

}  // namespace locomem::agent::speech::internal
