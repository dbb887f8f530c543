#include "wordnet_classifier.h"

#include <spdlog/spdlog.h>
#include <wn.h>

#include <algorithm>
#include <array>
#include <utility>

#include "wordnet_seeds.h"

namespace locomem::agent::local {
namespace {

/// Senses of a word are searched most frequent first. The first kDeepSenses
/// may reach a seed up to the seed's depth; rarer ones (up to kRareSenses)
/// only when they are the seed's own synset or directly below it ("scale"
/// is a kind of "climb" only in its fifth sense); rarer ones not at all.
constexpr int kDeepSenses = 3;
constexpr int kRareSenses = 8;
constexpr int kRareDepth = 1;
/// No seed is deeper than this; the hypernym search stops there.
constexpr int kMaxDepth = 3;
constexpr std::size_t kMaxWordLength = 40;

/// WordNet's C library keeps global state (open database files, static
/// buffers in its search and morphology code), so every call into it in the
/// process goes through this one mutex, whichever classifier makes it.
std::mutex& LibraryMutex() {
  static std::mutex mu;
  return mu;
}

/// The library prints its errors (a missing database file) on stderr by
/// default; they are reported once through the log instead.
int QuietMessage(char* /*message*/) {
  return -1;
}

/// Opens the database once per process (wninit itself is idempotent after
/// success; after a failure it is retried by the next classifier). Caller
/// holds LibraryMutex().
bool OpenWordNet() {
  display_message = QuietMessage;
  return wninit() == 0;
}

void LogUnavailableOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    spdlog::warn(
        "local backend: the WordNet database could not be opened (package wordnet-base, or WNSEARCHDIR); "
        "commands are read with the phrase table and the seed words only");
  });
}

int WnPos(WordClass c) {
  return c == WordClass::kNoun ? NOUN : VERB;
}

long long Key(int pos, long offset) {
  return (static_cast<long long>(pos) << 40) | static_cast<long long>(offset);
}

/// The word and its base forms in WordNet's morphology, word first; a
/// hyphenated word also as WordNet spells collocations ("step-ladder" ->
/// "step_ladder").
std::string Joined(std::string word) {
  std::replace(word.begin(), word.end(), '-', '_');
  return word;
}

std::vector<std::string> Lemmas(const std::string& word, int pos) {
  std::vector<std::string> out{word};
  if (word.find('-') != std::string::npos) out.push_back(Joined(word));
  std::string buf = word;
  for (char* m = morphstr(buf.data(), pos); m != nullptr; m = morphstr(nullptr, pos)) {
    std::string s(m);
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(std::move(s));
  }
  return out;
}

/// Naive lemmas for the fallback: "stepping" -> "step", "rising" -> "rise",
/// "crates" -> "crate", "boxes" -> "box", and the irregular past forms of
/// the verbs workers use ("got" -> "get").
std::vector<std::string> NaiveLemmas(const std::string& w) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kIrregular = {
      {{"got", "get"},
       {"sat", "sit"},
       {"stood", "stand"},
       {"took", "take"},
       {"went", "go"},
       {"gone", "go"},
       {"came", "come"},
       {"rose", "rise"},
       {"knelt", "kneel"},
       {"ran", "run"},
       {"bent", "bend"},
       {"crept", "creep"},
       {"leapt", "leap"},
       {"had", "have"}}};
  std::vector<std::string> out{w};
  for (const auto& [past, base] : kIrregular) {
    if (w == past) out.emplace_back(base);
  }
  auto strip = [&](std::string_view suffix) {
    if (w.size() <= suffix.size() + 2 || !w.ends_with(suffix)) return;
    const std::string stem = w.substr(0, w.size() - suffix.size());
    out.push_back(stem);
    out.push_back(stem + "e");
    if (stem.size() >= 2 && stem[stem.size() - 1] == stem[stem.size() - 2])
      out.push_back(stem.substr(0, stem.size() - 1));
  };
  strip("ing");
  strip("ed");
  strip("es");
  strip("s");
  return out;
}

}  // namespace

WordNetClassifier::WordNetClassifier() : WordNetClassifier(Options{}) {}

WordNetClassifier::WordNetClassifier(const Options& options) : cache_capacity_(options.cache_capacity) {
  for (const ConceptSeed& s : ConceptSeeds()) {
    WordConcepts& wc = seed_lemmas_[s.lemma];
    (s.pos == WordClass::kNoun ? wc.as_noun : wc.as_verb).Add(s.concepts);
  }
  if (!options.use_wordnet) return;
  std::lock_guard lock(LibraryMutex());
  if (!OpenWordNet()) {
    LogUnavailableOnce();
    return;
  }
  for (const ConceptSeed& s : ConceptSeeds()) {
    const int pos = WnPos(s.pos);
    std::string lemma = s.lemma;
    IndexPtr idx = index_lookup(lemma.data(), pos);
    if (idx == nullptr) continue;
    if (s.sense >= 1 && s.sense <= idx->off_cnt) {
      SeedHit& hit = seeds_[Key(pos, static_cast<long>(idx->offset[s.sense - 1]))];
      hit.concepts.Add(s.concepts);
      hit.max_depth = std::max(hit.max_depth, s.max_depth);
    }
    free_index(idx);
  }
  available_ = !seeds_.empty();
  if (!available_) LogUnavailableOnce();
}

WordConcepts WordNetClassifier::Classify(std::string_view word) const {
  if (word.empty() || word.size() > kMaxWordLength) return {};
  const std::string w(word);
  {
    std::shared_lock lock(cache_mu_);
    if (auto it = cache_.find(w); it != cache_.end()) return it->second;
  }
  const WordConcepts wc = available_ ? LookUp(w) : FromSeedLemmas(w);
  std::unique_lock lock(cache_mu_);
  ++lookups_;
  if (cache_.size() < cache_capacity_) cache_.emplace(w, wc);
  return wc;
}

ConceptSet WordNetClassifier::ClassifyCompound(std::string_view first, std::string_view second) const {
  if (!available_ || first.empty() || second.empty() || first.size() + second.size() + 1 > kMaxWordLength)
    return {};
  const std::string key = std::string(first) + "_" + std::string(second);
  {
    std::shared_lock lock(cache_mu_);
    if (auto it = compound_cache_.find(key); it != compound_cache_.end()) return it->second;
  }
  ConceptSet cs;
  {
    std::lock_guard lib(LibraryMutex());
    bool plural = false;
    cs = ClassifyPos(Lemmas(key, NOUN), key, NOUN, &plural);
  }
  std::unique_lock lock(cache_mu_);
  ++lookups_;
  if (compound_cache_.size() < cache_capacity_) compound_cache_.emplace(key, cs);
  return cs;
}

std::size_t WordNetClassifier::lookups() const {
  std::shared_lock lock(cache_mu_);
  return lookups_;
}

WordConcepts WordNetClassifier::LookUp(const std::string& word) const {
  std::lock_guard lock(LibraryMutex());
  WordConcepts wc;
  for (int pos : {VERB, NOUN}) {
    std::vector<std::string> lemmas = Lemmas(word, pos);
    if (pos == VERB)
      wc.as_verb = ClassifyPos(lemmas, word, pos, nullptr);
    else
      wc.as_noun = ClassifyPos(lemmas, word, pos, &wc.plural_noun);
    for (std::string& l : lemmas) {
      if (l != word && std::find(wc.lemmas.begin(), wc.lemmas.end(), l) == wc.lemmas.end())
        wc.lemmas.push_back(std::move(l));
    }
  }
  return wc;
}

WordConcepts WordNetClassifier::FromSeedLemmas(const std::string& word) const {
  WordConcepts wc;
  for (std::string& l : NaiveLemmas(word)) {
    if (l == word) continue;
    if (std::find(wc.lemmas.begin(), wc.lemmas.end(), l) == wc.lemmas.end())
      wc.lemmas.push_back(std::move(l));
  }
  auto try_lemma = [&](const std::string& l) {
    auto it = seed_lemmas_.find(l);
    if (it == seed_lemmas_.end()) return false;
    wc.as_verb = it->second.as_verb;
    wc.as_noun = it->second.as_noun;
    wc.plural_noun = l != word && word.ends_with("s");
    return true;
  };
  if (!try_lemma(word)) {
    for (const std::string& l : wc.lemmas) {
      if (try_lemma(l)) break;
    }
  }
  return wc;
}

// Caller holds LibraryMutex(). Wholes (part holonyms) are returned negated.
const std::vector<long>& WordNetClassifier::Parents(int pos, long offset) const {
  auto [it, inserted] = parents_.try_emplace(Key(pos, offset));
  if (!inserted) return it->second;
  SynsetPtr ss = read_synset(pos, offset, nullptr);
  if (ss == nullptr) return it->second;
  for (int p = 0; p < ss->ptrcount; ++p) {
    const int type = ss->ptrtyp[p];
    // A part counts as its whole ("rung" of a ladder), one step only.
    if ((type == HYPERPTR || type == INSTANCE) && ss->ppos[p] == pos) it->second.push_back(ss->ptroff[p]);
    if (pos == NOUN && type == ISPARTPTR && ss->ppos[p] == pos) it->second.push_back(-ss->ptroff[p]);
  }
  free_synset(ss);
  return it->second;
}

// Caller holds LibraryMutex().
ConceptSet WordNetClassifier::ClassifyPos(const std::vector<std::string>& lemmas, const std::string& word,
                                          int pos, bool* plural) const {
  // Cost of a hit: sense rank + hypernym steps. The cheapest specific class
  // wins; generic travel (kMove) only when nothing specific is reached, so
  // "rise" is standing up (its third sense) rather than moving upward.
  int best_cost = 1 << 20;
  ConceptSet best;
  int best_generic = 1 << 20;
  for (const std::string& lemma : lemmas) {
    std::string buf = lemma;
    IndexPtr idx = index_lookup(buf.data(), pos);
    if (idx == nullptr) continue;
    for (int sense = 0; sense < std::min(idx->off_cnt, kRareSenses); ++sense) {
      const int depth_limit = sense < kDeepSenses ? kMaxDepth : kRareDepth;
      std::vector<long> frontier{static_cast<long>(idx->offset[sense])};
      for (int depth = 0; depth <= depth_limit && !frontier.empty(); ++depth) {
        std::vector<long> next;
        for (long off : frontier) {
          if (auto it = seeds_.find(Key(pos, off)); it != seeds_.end()) {
            // The nearest seed decides for this path; nothing above it counts.
            if (depth <= it->second.max_depth) {
              const int cost = sense + depth;
              if (it->second.concepts.Has(Concept::kMove) &&
                  it->second.concepts == ConceptSet{Concept::kMove}) {
                best_generic = std::min(best_generic, cost);
              } else if (cost < best_cost) {
                best_cost = cost;
                best = it->second.concepts;
                // A base form other than the word as said: a plural.
                if (plural != nullptr) *plural = lemma != word && lemma != Joined(word);
              } else if (cost == best_cost) {
                best.Add(it->second.concepts);
              }
            }
            continue;
          }
          for (long parent : Parents(pos, off)) {
            if (parent >= 0)
              next.push_back(parent);
            else if (depth == 0)
              next.push_back(-parent);  // a whole: only from the word's own sense
          }
        }
        frontier = std::move(next);
      }
    }
    free_index(idx);
  }
  if (best.Empty() && best_generic < (1 << 20)) best.Add(Concept::kMove);
  return best;
}

}  // namespace locomem::agent::local
