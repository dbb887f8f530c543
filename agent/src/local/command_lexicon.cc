#include "command_lexicon.h"

#include <algorithm>
#include <cctype>
#include <string_view>
#include <unordered_map>

namespace locomem::agent::local {
namespace {

using C = Concept;

struct GrammarWord {
  std::string_view word;
  ConceptSet concepts;
};

// The closed classes of spoken English the rules read. These are grammar,
// not vocabulary: WordNet has no hypernyms for them.
const GrammarWord kGrammar[] = {
    // Directions.
    {"up", {C::kUp}},
    {"upward", {C::kUp}},
    {"upwards", {C::kUp}},
    {"uphill", {C::kUp}},
    {"upper", {C::kUp}},
    {"higher", {C::kUp}},
    {"above", {C::kUp}},
    {"top", {C::kUp}},
    {"upstairs", {C::kUp, C::kStairs}},
    {"down", {C::kDown}},
    {"downward", {C::kDown}},
    {"downwards", {C::kDown}},
    {"downhill", {C::kDown}},
    {"below", {C::kDown}},
    {"bottom", {C::kDown}},
    {"downstairs", {C::kDown, C::kStairs}},
    {"forward", {C::kForward}},
    {"forwards", {C::kForward}},
    {"ahead", {C::kForward}},
    {"straight", {C::kForward}},
    {"along", {C::kForward}},
    {"onward", {C::kForward}},
    {"onwards", {C::kForward}},
    {"around", {C::kForward}},
    {"through", {C::kForward}},
    {"on", {C::kForward}},
    {"back", {C::kBack, C::kMove}},
    {"backward", {C::kBack}},
    {"backwards", {C::kBack}},
    {"return", {C::kBack, C::kMove}},
    {"returning", {C::kBack, C::kMove}},
    {"off", {C::kOff}},
    {"over", {C::kOverParticle}},
    {"across", {C::kOverParticle}},
    {"past", {C::kOverParticle}},
    {"atop", {C::kOverParticle}},
    {"under", {C::kUnder}},
    {"underneath", {C::kUnder}},
    {"beneath", {C::kUnder}},
    // Repetition.
    {"again", {C::kAgain}},
    {"another", {C::kAgain, C::kDeterminer}},
    {"more", {C::kAgain}},
    {"repeat", {C::kAgain}},
    // Unnamed obstacles.
    {"something", {C::kThing}},
    {"thing", {C::kThing}},
    {"object", {C::kThing}},
    {"debris", {C::kThing}},
    {"it", {C::kThing}},
    {"one", {C::kThing}},
    {"this", {C::kThing, C::kDeterminer}},
    {"that", {C::kThing, C::kDeterminer}},
    {"these", {C::kThings, C::kDeterminer}},
    {"those", {C::kThings, C::kDeterminer}},
    {"them", {C::kThings}},
    {"things", {C::kThings}},
    {"objects", {C::kThings}},
    {"stuff", {C::kThings}},
    // Tense: a cue of intent, completed by a marker.
    {"will", {C::kFutureCue, C::kFutureMarker}},
    {"shall", {C::kFutureCue, C::kFutureMarker}},
    {"about", {C::kFutureCue, C::kFutureMarker}},
    {"to", {C::kFutureMarker}},
    {"going", {C::kFutureCue, C::kMove}},
    {"gonna", {C::kFutureCue}},
    {"want", {C::kFutureCue}},
    {"plan", {C::kFutureCue}},
    {"planning", {C::kFutureCue}},
    {"let", {C::kFutureCue}},
    {"need", {C::kFutureCue}},
    {"got", {C::kFutureCue}},
    {"try", {C::kFutureCue}},
    {"trying", {C::kFutureCue}},
    // Light verbs of movement ("getting past this one").
    {"get", {C::kMove}},
    {"gets", {C::kMove}},
    {"getting", {C::kMove}},
    // Negation and what ends its scope.
    {"not", {C::kNegator}},
    {"no", {C::kNegator}},
    {"never", {C::kNegator}},
    {"stop", {C::kNegator}},
    {"without", {C::kNegator}},
    {"instead", {C::kNegator}},
    {"but", {C::kScopeBreak}},
    {"and", {C::kScopeBreak}},
    {"just", {C::kScopeBreak}},
    {"so", {C::kScopeBreak}},
    // Determiners: a noun follows.
    {"the", {C::kDeterminer}},
    {"a", {C::kDeterminer}},
    {"an", {C::kDeterminer}},
    {"my", {C::kDeterminer}},
    {"your", {C::kDeterminer}},
    {"our", {C::kDeterminer}},
    {"his", {C::kDeterminer}},
    {"her", {C::kDeterminer}},
    {"their", {C::kDeterminer}},
    {"its", {C::kDeterminer}},
    {"some", {C::kDeterminer}},
    {"each", {C::kDeterminer}},
    {"every", {C::kDeterminer}},
};

/// Words after which a verb follows: subjects, auxiliaries, "to", adverbs
/// that start a clause. (No classes of their own.)
constexpr std::string_view kBeforeVerb[] = {
    "i",    "we", "you",  "he",   "she",   "they",   "am",     "are",       "is",      "was",
    "were", "be", "been", "can",  "must",  "should", "could",  "would",     "may",     "might",
    "us",   "me", "now",  "then", "still", "also",   "slowly", "carefully", "quickly", "time"};

const std::unordered_map<std::string_view, ConceptSet>& GrammarTable() {
  static const std::unordered_map<std::string_view, ConceptSet> table = [] {
    std::unordered_map<std::string_view, ConceptSet> t;
    for (const GrammarWord& g : kGrammar) t.emplace(g.word, g.concepts);
    return t;
  }();
  return table;
}

const ConceptSet* Grammar(const std::string& w) {
  const auto& t = GrammarTable();
  auto it = t.find(w);
  return it == t.end() ? nullptr : &it->second;
}

bool IsBeforeVerb(const std::string& w) {
  return std::find(std::begin(kBeforeVerb), std::end(kBeforeVerb), w) != std::end(kBeforeVerb);
}

bool IsContent(const std::string& w) {
  return Grammar(w) == nullptr && !IsBeforeVerb(w) && !w.empty() &&
         std::isalpha(static_cast<unsigned char>(w.front()));
}

}  // namespace

CommandLexicon::CommandLexicon() : CommandLexicon(Options{}) {}

CommandLexicon::CommandLexicon(Options options)
    : wordnet_(options.wordnet), site_phrases_(std::move(options.site_phrases)) {}

namespace {

bool WordMatches(const std::string& token, const WordConcepts& info, const std::string& phrase_word) {
  return token == phrase_word ||
         std::find(info.lemmas.begin(), info.lemmas.end(), phrase_word) != info.lemmas.end();
}

/// Length of the longest phrase of `table` matching at `i` (0: none).
std::size_t MatchPhrase(const std::vector<Phrase>& table, const std::vector<std::string>& tokens,
                        const std::vector<WordConcepts>& info, std::size_t i, const Phrase** match) {
  std::size_t best = 0;
  for (const Phrase& p : table) {
    if (p.words.size() <= best || i + p.words.size() > tokens.size()) continue;
    bool ok = true;
    for (std::size_t k = 0; k < p.words.size() && ok; ++k)
      ok = WordMatches(tokens[i + k], info[i + k], p.words[k]);
    if (ok) {
      best = p.words.size();
      *match = &p;
    }
  }
  return best;
}

}  // namespace

CommandUnit CommandLexicon::ContentWord(const std::vector<std::string>& tokens, const WordConcepts& wc,
                                        std::size_t i, const std::vector<CommandUnit>& before) const {
  const std::string& w = tokens[i];
  CommandUnit u{w, {}, false, false};
  // A noun follows a determiner, possibly after one modifier ("the metal
  // grating", "this low ceiling"); a verb follows a subject, an auxiliary or
  // "to", starts the command, or is an -ing / -ed form.
  auto is_det = [&](std::size_t back) {
    return before.size() >= back && before[before.size() - back].concepts.Has(Concept::kDeterminer);
  };
  const bool noun_context = is_det(1) || (is_det(2) && !before.back().concepts.Has(Concept::kMove) &&
                                          !before.back().concepts.Has(Concept::kWalk));
  const bool verb_context =
      i == 0 || IsBeforeVerb(tokens[i - 1]) ||
      before.back().concepts.Intersects(ConceptSet{Concept::kFutureMarker, Concept::kNegator}) ||
      w.ends_with("ing") || w.ends_with("ed");
  if (noun_context) {
    u.concepts = wc.as_noun;
    u.plural = wc.plural_noun;
  } else if (verb_context && !wc.as_verb.Empty()) {
    u.concepts = wc.as_verb;
  } else {
    u.concepts = wc.as_verb;
    u.concepts.Add(wc.as_noun);
    u.plural = wc.plural_noun;
  }
  u.from_wordnet = wordnet_.available() && !u.concepts.Empty();
  return u;
}

std::vector<CommandUnit> CommandLexicon::Annotate(const std::vector<std::string>& tokens) const {
  // Each word is looked up once (cached across commands); grammar words
  // too, for their lemmas ("getting up" matches "get up").
  std::vector<WordConcepts> info(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) info[i] = wordnet_.Classify(tokens[i]);
  std::vector<CommandUnit> units;
  for (std::size_t i = 0; i < tokens.size();) {
    const Phrase* phrase = nullptr;
    std::size_t len = MatchPhrase(site_phrases_, tokens, info, i, &phrase);
    if (len == 0) len = MatchPhrase(ConstructionPhrases(), tokens, info, i, &phrase);
    if (len > 0) {
      std::string text = tokens[i];
      for (std::size_t k = 1; k < len; ++k) text += " " + tokens[i + k];
      units.push_back({std::move(text), phrase->concepts, false, false});
      i += len;
      continue;
    }
    if (const ConceptSet* g = Grammar(tokens[i])) {
      units.push_back({tokens[i], *g, false, false});
      ++i;
      continue;
    }
    if (i + 1 < tokens.size() && IsContent(tokens[i]) && IsContent(tokens[i + 1])) {
      const ConceptSet compound = wordnet_.ClassifyCompound(tokens[i], tokens[i + 1]);
      if (!compound.Empty()) {
        units.push_back({tokens[i] + " " + tokens[i + 1], compound, false, true});
        i += 2;
        continue;
      }
    }
    units.push_back(ContentWord(tokens, info[i], i, units));
    ++i;
  }
  return units;
}

}  // namespace locomem::agent::local
