#include "construction_phrases.h"

#include <cctype>
#include <sstream>

#include "locomem/agent/local/construction_idioms.h"
#include "locomem/text.h"

namespace locomem::agent::local {
namespace {

using locomem::text::Trim;

using C = Concept;

struct Entry {
  const char* words;
  ConceptSet concepts;
};

// Each entry says what WordNet lacks or misreads about it.
const Entry kEntries[] = {
    // ---- Posture idioms (WordNet has the verbs, not these expressions) ----
    // "get" alone is a light verb; "getting up on the stepladder" is a climb.
    {"get up", {C::kStand, C::kUp}},
    {"get back up", {C::kStand, C::kUp}},
    {"on my feet", {C::kStand}},
    {"to my feet", {C::kStand}},
    {"on your feet", {C::kStand}},
    {"to your feet", {C::kStand}},
    {"get down", {C::kGetDown}},  // lower oneself, or come down off something
    {"take a seat", {C::kSit}},   // the noun "seat" alone is furniture
    {"have a seat", {C::kSit}},
    {"grab a seat", {C::kSit}},
    {"take a load off", {C::kSit}},
    {"take a breather", {C::kSit}},
    {"upright", {C::kUpright}},  // an adjective: no hypernyms
    {"duck under", {C::kBend, C::kUnder}},
    {"squeeze through", {C::kBend}},  // WordNet's "squeeze" is to press
    {"squeeze under", {C::kBend, C::kUnder}},
    {"get under", {C::kBend, C::kUnder}},
    {"mind my head", {C::kOverhead}},  // the warning of low clearance
    {"mind your head", {C::kOverhead}},
    {"watch my head", {C::kOverhead}},
    {"watch your head", {C::kOverhead}},
    {"low clearance", {C::kOverhead}},
    {"low headroom", {C::kOverhead}},
    {"low opening", {C::kOverhead}},
    {"low ceiling", {C::kOverhead}},
    {"low beam", {C::kOverhead}},
    {"tight space", {C::kOverhead}},
    {"confined space", {C::kOverhead}},
    // ---- Stepping over ----
    {"over to", {C::kDestination}},  // "walking over to the office": a place, not an obstacle
    {"over there", {C::kDestination}},
    {"over here", {C::kDestination}},
    {"trip hazard", {C::kThing}},
    // ---- Ladders: the kinds a site names ----
    {"a-frame", {C::kLadder, C::kConstructionLadder}},
    {"platform ladder", {C::kLadder, C::kConstructionLadder}},
    {"construction", {C::kConstructionLadder}},  // as in "construction ladder"; alone no ladder
    {"folding", {C::kConstructionLadder}},
    {"trestle", {C::kConstructionLadder}},
    {"leaning", {C::kConstructionLadder}},
    {"cat ladder", {C::kLadder, C::kVerticalLadder}},
    {"wall ladder", {C::kLadder, C::kVerticalLadder}},
    {"fixed ladder", {C::kLadder, C::kVerticalLadder}},
    {"vertical", {C::kVerticalLadder}},
    {"fixed", {C::kVerticalLadder}},
    {"cage", {C::kVerticalLadder}},
    {"caged", {C::kVerticalLadder}},
    {"wall-mounted", {C::kVerticalLadder}},
    // A step ladder has flat treads; rungs are a straight ladder's.
    {"rung", {C::kLadder, C::kVerticalLadder}},
    // ---- Stairs and levels ----
    {"go topside", {C::kMove, C::kUp}},
    {"topside", {C::kUp}},
    {"up top", {C::kUp}},
    {"stairwell", {C::kStairs}},  // WordNet: the shaft, not the stairs
    // ---- Obstacles on the floor: site senses ----
    {"pipework", {C::kPipe}},  // WordNet: organ pipes
    {"ductwork", {C::kPipe}},
    {"cabling", {C::kPipe}},
    {"wiring", {C::kPipe}},
    {"rebar", {C::kPipe}},
    {"extension lead", {C::kPipe}},
    {"trailing lead", {C::kPipe}},
    {"scaffold tube", {C::kPipe}},
    {"cable tray", {C::kPipe}},
    {"scaffold pole", {C::kPipe}},
    {"pallet", {C::kBox}},  // WordNet: a platform, which would read as floor
    {"block", {C::kBox}},   // breeze blocks, concrete blocks
    {"breeze block", {C::kBox}},
    {"cinder block", {C::kBox}},
    // ---- Surfaces: site senses ----
    {"grate", {C::kGround}},  // WordNet: a fire grate
    {"grating", {C::kGround}},
    {"mezzanine", {C::kGround}},
    {"slab", {C::kGround}},
    // ---- Movement idioms ----
    {"make my way", {C::kMove}},
    {"make our way", {C::kMove}},
    {"carry on", {C::kMove, C::kForward}},
    {"keep going", {C::kMove, C::kForward}},
    {"press on", {C::kMove, C::kForward}},
};

std::vector<std::string> Words(std::string_view text) {
  std::vector<std::string> out;
  std::istringstream in{std::string(text)};
  for (std::string w; in >> w;) out.push_back(std::move(w));
  return out;
}

}  // namespace

const std::vector<Phrase>& ConstructionPhrases() {
  static const std::vector<Phrase> table = [] {
    std::vector<Phrase> t;
    for (const Entry& e : kEntries) t.push_back({Words(e.words), e.concepts});
    return t;
  }();
  return table;
}

Result<std::vector<Phrase>> ParsePhrases(std::string_view text) {
  std::vector<Phrase> out;
  int line_no = 0;
  while (!text.empty()) {
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = Trim(line);
    if (line.empty()) continue;
    const std::string where = "command phrases line " + std::to_string(line_no);
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) return InvalidArgument(where + ": expected 'words = class[, class]'");
    Phrase p;
    std::string lower(Trim(line.substr(0, eq)));
    for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    p.words = Words(lower);
    if (p.words.empty()) return InvalidArgument(where + ": no words before '='");
    std::string_view classes = line.substr(eq + 1);
    while (!classes.empty()) {
      const auto comma = classes.find(',');
      const std::string_view name = Trim(classes.substr(0, comma));
      classes = comma == std::string_view::npos ? std::string_view{} : classes.substr(comma + 1);
      if (name.empty()) continue;
      const auto c = ConceptFromName(name);
      if (!c) return InvalidArgument(where + ": unknown class '" + std::string(name) + "'");
      p.concepts.Add(*c);
    }
    if (p.concepts.Empty()) return InvalidArgument(where + ": no class after '='");
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<std::string> ConstructionIdiomTexts() {
  std::vector<std::string> out;
  for (const Phrase& p : ConstructionPhrases()) {
    std::string text;
    for (const auto& w : p.words) text += (text.empty() ? "" : " ") + w;
    out.push_back(std::move(text));
  }
  return out;
}

}  // namespace locomem::agent::local
