// The frames and word lists of site commands (see command_corpus.h).
#include "command_corpus.h"

#include <cctype>

#include "locomem/agent/local/construction_idioms.h"

namespace locomem::agent::speech::internal {
namespace {

using List = std::vector<std::string_view>;

// Openers that put a verb in its -ing form ("I'm climbing") or base form
// ("let me climb").
// "I am" is left out: the recogniser then hears the contraction the way
// workers write it ("I'm"), and both mean the same.
const List kIngOpeners = {"",     "i'm",  "we're", "now i'm", "okay i'm", "alright i'm",
                          "just", "okay", "now",   "right",   "still"};
const List kBaseOpeners = {"i'm going to", "i'm gonna", "going to",  "gonna",  "i want to",
                           "i wanna",      "i need to", "i have to", "let me", "let's",
                           "time to",      "about to",  "i'll",      "we'll",  "we need to"};
// Commands sometimes follow one another ("then going up", "so I'll duck"): a
// few sentences start with a sequencing word too, rarely enough that a
// command's first word is not heard as one. "and" joins commands inside a
// sentence ("I'm on the landing and I'll go down", AddStatements) but does not
// open one: a short "I'm" sounds like it, and "I'm" opens far more commands.
const List kSequencers = {"then", "so"};
constexpr std::size_t kSequencedEvery = 10;  ///< one sentence in this many gets a sequenced copy
constexpr double kSequencedWeight = 0.1;     ///< of the sentence's weight
// Words that may close a command (the first: none). Most commands end
// without one: a closer word ends only every other -ing sentence of a frame
// (see CommandCorpus).
const List kClosers = {"", "now", "here", "there", "again", "real quick", "carefully", "slowly"};
const List kDeterminers = {"the", "this", "that", "these",   "those",    "some",
                           "a",   "an",   "my",   "another", "the next", "the other"};

struct Verb {
  std::string_view ing;
  std::string_view base;
};

// One kind of movement: verbs, the directions they take, and what they act on.
struct MoveFrame {
  std::vector<Verb> verbs;
  List directions;
  List things;       ///< after a determiner; empty: the frame ends at the direction
  List pronouns;     ///< things without a determiner ("over something", "under here")
  bool bare = true;  ///< "going up" and "going" alone are commands too
};

const std::vector<MoveFrame>& Frames() {
  static const std::vector<MoveFrame> kFrames = {
      // Ladders, stairs and levels: up and down.
      {{{"climbing", "climb"},
        {"going", "go"},
        {"heading", "head"},
        {"getting", "get"},
        {"coming", "come"},
        {"moving", "move"},
        {"stepping", "step"},
        {"making my way", "make my way"}},
       {"up", "down", "up on", "down from", "off", "onto", "up to", "down to", "back up", "back down"},
       {"ladder",
        "step ladder",
        "stepladder",
        "a-frame ladder",
        "a-frame",
        "construction ladder",
        "folding ladder",
        "platform ladder",
        "extension ladder",
        "vertical ladder",
        "fixed ladder",
        "wall ladder",
        "cat ladder",
        "caged ladder",
        "straight ladder",
        "metal ladder",
        "aluminum ladder",
        "wooden ladder",
        "fiberglass ladder",
        "tall ladder",
        "short ladder",
        "rungs",
        "stairs",
        "staircase",
        "steps",
        "stairway",
        "stairwell",
        "flight of stairs",
        "scaffold",
        "scaffolding",
        "platform",
        "roof",
        "deck",
        "mezzanine",
        "mechanical mezzanine",
        "landing",
        "catwalk",
        "next floor",
        "next level",
        "upper level",
        "lower level",
        "ramp",
        "ladder again",
        "hatch",
        "loading dock",
        "trench",
        "pit",
        "manhole",
        "ground floor",
        "basement"},
       {}},
      // Lowering oneself: downwards only.
      {{{"lowering myself", "lower myself"}, {"lowering", "lower"}, {"dropping", "drop"}},
       {"down", "down from", "down to", "back down", "off", "onto"},
       {"ladder", "stepladder", "vertical ladder", "fixed ladder", "stairs", "steps", "platform", "scaffold",
        "ledge", "trench", "pit", "manhole", "hatch", "lower level"},
       {}},
      // Climbing as a verb of its own ("climb the stairs", "descend the ladder").
      {{{"climbing", "climb"},
        {"ascending", "ascend"},
        {"descending", "descend"},
        {"taking", "take"},
        {"using", "use"},
        {"mounting", "mount"}},
       {""},
       {"ladder", "step ladder", "construction ladder", "vertical ladder", "fixed ladder", "wall ladder",
        "stairs", "staircase", "steps", "stairway"},
       {}},
      // Level ground: forward, to a place.
      {{{"walking", "walk"},
        {"going", "go"},
        {"heading", "head"},
        {"moving", "move"},
        {"coming", "come"},
        {"carrying on", "carry on"},
        {"continuing", "continue"},
        {"walking over", "walk over"},
        {"making my way", "make my way"},
        {"pushing", "push"}},
       {"forward", "ahead",   "straight", "straight ahead", "on",      "to",      "over to",
        "toward",  "towards", "across",   "along",          "through", "back to", "into",
        "down",    "around",  "past",     "out to",         "out of",  "onward"},
       {"next area",
        "area",
        "other side",
        "office",
        "site",
        "room",
        "hallway",
        "corridor",
        "door",
        "gate",
        "truck",
        "trailer",
        "entrance",
        "exit",
        "work area",
        "storage area",
        "yard",
        "floor",
        "wall",
        "corner",
        "end",
        "bay",
        "column",
        "north side",
        "front",
        "back",
        "break room",
        "lunch area",
        "car park",
        "parking lot",
        "shed",
        "container",
        "tool crib",
        "tools",
        "materials",
        "crane",
        "forklift",
        "elevator",
        "lift",
        "mechanical room",
        "electrical room",
        "boiler room",
        "plant room",
        "pump room",
        "mezzanine",
        "landing",
        "walkway",
        "catwalk",
        "loading bay"},
       {}},
      // Walking on a surface.
      {{{"walking", "walk"},
        {"stepping", "step"},
        {"standing", "stand"},
        {"moving", "move"},
        {"going", "go"},
        {"working", "work"}},
       {"on", "onto", "across", "along", "over", "off"},
       {"grate",     "metal grate",   "grating",  "steel grating", "metal plate", "steel plate", "metal deck",
        "decking",   "plywood",       "concrete", "slab",          "gravel",      "mud",         "wet floor",
        "ice",       "uneven ground", "catwalk",  "walkway",       "planks",      "boards",      "roof",
        "rebar mat", "insulation",    "sheeting", "tiles",         "carpet",      "dirt",        "grass"},
       {},
       false},
      // Obstacles on the floor.
      {{{"stepping", "step"},
        {"going", "go"},
        {"climbing", "climb"},
        {"getting", "get"},
        {"walking", "walk"},
        {"hopping", "hop"},
        {"jumping", "jump"},
        {"moving", "move"}},
       {"over", "across", "past", "around", "across from", "over top of"},
       {"box",    "boxes", "crate",  "crates",  "pipe",      "pipes",       "pipework", "beam",
        "pallet", "cable", "cables", "hose",    "bucket",    "barrier",     "rebar",    "lumber",
        "plank",  "board", "bundle", "conduit", "duct",      "ductwork",    "debris",   "obstacle",
        "tray",   "curb",  "kerb",   "rail",    "threshold", "trip hazard", "bag",      "cement bags",
        "stuff",  "thing", "mess",   "wiring"},
       {"something", "it", "this", "that", "them", "these", "those", "stuff"}},
      // Crossing: the verb carries the direction.
      {{{"crossing", "cross"}, {"crossing over", "cross over"}},
       {""},
       {"grate", "steel plate", "trench plate", "walkway", "catwalk", "pipes", "cables", "hose", "barrier",
        "rail", "beam", "trench", "road", "yard", "floor", "deck", "ramp", "gap"},
       {"it", "this", "that", "here"},
       false},
      // Low spaces.
      {{{"ducking", "duck"},
        {"crouching", "crouch"},
        {"crawling", "crawl"},
        {"going", "go"},
        {"squeezing", "squeeze"},
        {"bending", "bend"},
        {"getting", "get"},
        {"stooping", "stoop"},
        {"moving", "move"},
        {"sliding", "slide"}},
       {"under", "through", "below", "beneath", "into", "past", "down under", "in under", "underneath"},
       {"beam",     "low beam",      "low ceiling",   "low space",     "ceiling",      "duct",
        "ductwork", "pipes",         "pipe",          "opening",       "gap",          "crawl space",
        "tunnel",   "scaffold",      "scaffolding",   "platform",      "table",        "truss",
        "joists",   "low clearance", "overhang",      "barrier",       "tape",         "railing",
        "conveyor", "low opening",   "overhead beam", "overhead pipe", "overhead duct"},
       {"something", "it", "this", "that", "here", "there"}},
      // Sitting and standing.
      {{{"sitting", "sit"},
        {"sitting down", "sit down"},
        {"taking a seat", "take a seat"},
        {"resting", "rest"},
        {"getting up", "get up"},
        {"standing up", "stand up"},
        {"standing", "stand"}},
       {"on", "down on", "up from", "off", "at", "in"},
       {"bench", "chair", "seat", "stool", "bucket", "box", "crate", "ground", "floor", "step", "table",
        "pallet", "tailgate"},
       {}},
  };
  return kFrames;
}

// Whole commands that follow no frame: postures, warnings and vague intents.
const List kIdioms = {"sitting down",
                      "sit down",
                      "taking a seat",
                      "take a seat",
                      "have a seat",
                      "taking a break",
                      "take a break",
                      "resting a bit",
                      "let me rest here",
                      "standing up",
                      "stand up",
                      "getting up",
                      "get up",
                      "standing back up",
                      "back to work",
                      "break's over",
                      "okay let's go",
                      "let's go",
                      "moving on",
                      "over there",
                      "over here",
                      "continuing",
                      "up i go",
                      "up we go",
                      "down we go",
                      "here we go",
                      "heading up",
                      "heading down",
                      "heading upstairs",
                      "heading downstairs",
                      "going upstairs",
                      "going downstairs",
                      "coming down now",
                      "going up here",
                      "let me get up there",
                      "let's get up top",
                      "going up there",
                      "time to head back down",
                      "getting off this thing",
                      "getting past this",
                      "getting over this",
                      "over this thing",
                      "careful here",
                      "careful stepping",
                      "mind the floor",
                      "watch my head",
                      "mind my head",
                      "watch your head",
                      "watch your step",
                      "watch my step",
                      "squeezing past",
                      "going through here",
                      "i'm walking",
                      "walking forward",
                      "just walking straight",
                      "walking ahead",
                      "i'm stepping over",
                      "i'm climbing",
                      "i'm ducking",
                      "i'm crouching",
                      "on my way",
                      "on my feet",
                      "get down",
                      "getting down",
                      "low clearance",
                      "tight space",
                      "up top",
                      "go topside",
                      "hold on",
                      "one second",
                      "wait",
                      "stop",
                      "okay",
                      "alright",
                      "yes",
                      "no",
                      "coming through",
                      "almost there"};

std::string Join(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) {
    if (p.empty()) continue;
    if (!out.empty()) out += ' ';
    out += p;
  }
  return out;
}

void Add(std::vector<CorpusSentence>& out, const std::string& text, double weight) {
  auto words = SpeechWords(text);
  if (!words.empty()) out.push_back({std::move(words), weight});
}

// Where the worker is, and what is in the way: statements that come before,
// or instead of, a command ("I'm on the mezzanine and I'll walk", "there's a
// pipe overhead").
const List kWhereAmI = {"i'm on",   "i'm at",    "i'm in",      "i'm by",
                        "i'm near", "i'm up on", "i'm down in", "we're on"};
const List kPlaces = {"roof",
                      "platform",
                      "scaffold",
                      "mezzanine",
                      "mechanical mezzanine",
                      "landing",
                      "deck",
                      "ladder",
                      "stairs",
                      "top",
                      "bottom",
                      "ground floor",
                      "next level",
                      "upper level",
                      "lower level",
                      "mechanical room",
                      "electrical room",
                      "boiler room",
                      "walkway",
                      "catwalk",
                      "loading dock",
                      "site",
                      "trench",
                      "basement",
                      "second floor"};
const List kThereIs = {"there's", "there is", "watch out there's", "careful there's", "i see"};
// "a" or "an" by the noun's first letter (IndefiniteArticle), then these.
const List kHazardDeterminers = {"", "another", "the"};
const List kHazards = {"pipe",     "beam",     "box",     "crate",       "cable",    "hose",
                       "step",     "gap",      "hole",    "drop",        "ladder",   "ledge",
                       "curb",     "rail",     "railing", "duct",        "low beam", "low ceiling",
                       "overhead", "obstacle", "opening", "trip hazard", "puddle",   "pallet",
                       "bucket",   "board",    "plank",   "bundle",      "low pipe", "overhead beam"};
const List kHazardPlaces = {"",         "here",     "ahead",       "in the way", "in front of me",
                            "overhead", "up ahead", "on the floor"};
// What follows a statement: "... and I'll walk", "... so I'm going to duck".
const List kFollowers = {"and i'll", "so i'll", "and i'm going to", "and then i'll", "so i'm gonna", "i'll"};
const List kFollowUps = {"walk",           "walk on",    "walk over", "walk through", "climb up",
                         "climb down",     "go up",      "go down",   "step over",    "step over it",
                         "duck",           "duck under", "bend down", "crouch down",  "crawl under",
                         "go around",      "sit down",   "stand up",  "keep going",   "take the stairs",
                         "use the ladder", "go under",   "head down", "head up"};

std::string_view IndefiniteArticle(std::string_view noun) {
  return std::string_view("aeiou").find(noun.front()) != std::string_view::npos ? "an" : "a";
}

void AddStatements(std::vector<CorpusSentence>& out, double total_weight) {
  std::vector<std::string> statements;
  for (std::string_view where : kWhereAmI) {
    for (std::string_view place : kPlaces) statements.push_back(Join({where, "the", place}));
  }
  for (std::string_view there : kThereIs) {
    for (std::string_view det : kHazardDeterminers) {
      for (std::string_view hazard : kHazards) {
        const std::size_t k = statements.size();
        std::string_view place = kHazardPlaces[k % kHazardPlaces.size()];
        if (hazard.find(place) != std::string_view::npos) place = {};  // no "overhead beam overhead"
        statements.push_back(Join({there, det.empty() ? IndefiniteArticle(hazard) : det, hazard, place}));
      }
    }
  }
  for (std::string_view there : kThereIs) statements.push_back(Join({there, "something", "in the way"}));
  // Half the weight for the statement alone, half for it followed by a command.
  const double w = total_weight / (2.0 * static_cast<double>(statements.size()));
  for (std::size_t k = 0; k < statements.size(); ++k) {
    Add(out, statements[k], w);
    // Followers and follow-ups rotate independently: every pair appears.
    Add(out,
        Join({statements[k], kFollowers[k % kFollowers.size()],
              kFollowUps[(k / kFollowers.size()) % kFollowUps.size()]}),
        w);
  }
}

// Why the worker moves: "sitting down to inspect this", "going up to check
// the valve".
const List kPurposeLeads = {"sitting down", "kneeling down", "crouching down", "bending down", "stopping",
                            "going up",     "climbing up",   "heading over",   "going over",   "getting down",
                            "reaching up",  "stepping in",   "going down",     "climbing down"};
const List kActivities = {"inspect", "check",  "look at", "fix",     "grab",   "pick up",       "measure",
                          "install", "clean",  "mark",    "tie off", "secure", "move",          "drill",
                          "fasten",  "adjust", "reach",   "weld",    "paint",  "take a look at"};
const List kPurposeObjects = {"this",      "that",      "it",       "something",   "the pipe",  "the beam",
                              "the valve", "the panel", "the duct", "the cable",   "the work",  "the anchor",
                              "the bolts", "my tools",  "the wall", "the ceiling", "the floor", "the light"};

void AddPurposes(std::vector<CorpusSentence>& out, double total_weight) {
  const double w =
      total_weight / static_cast<double>(kPurposeLeads.size() * kActivities.size() * kPurposeObjects.size());
  for (std::string_view lead : kPurposeLeads) {
    for (std::string_view activity : kActivities) {
      for (std::string_view object : kPurposeObjects) {
        const std::size_t k = out.size();
        Add(out, Join({kIngOpeners[k % kIngOpeners.size()], lead, "to", activity, object}), w);
      }
    }
  }
}

}  // namespace

const std::vector<std::pair<std::string_view, std::string_view>>& CorpusPronunciations() {
  // Site words of the corpus that the CMU dictionary lacks (CMU phone set).
  static const std::vector<std::pair<std::string_view, std::string_view>> kWords = {
      {"break's", "B R EY K S"},     {"cabling", "K EY B L IH NG"}, {"ductwork", "D AH K T W ER K"},
      {"pipework", "P AY P W ER K"}, {"topside", "T AA P S AY D"},
  };
  return kWords;
}

std::vector<std::string> SpeechWords(std::string_view sentence) {
  std::vector<std::string> words;
  std::string cur;
  for (char ch : sentence) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || ch == '\'') {
      cur += static_cast<char>(std::tolower(c));
    } else if (!cur.empty()) {
      words.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) words.push_back(std::move(cur));
  bool quoting = false;  // a quotation opened by an earlier word is still open
  for (auto& w : words) {
    // A dropped g is the same word: "goin'" is "going" (as NIST scoring's
    // global mapping files treat it). The quote that closes a quotation
    // ("'cabin'", "the 'main cabin' door") is not a dropped g.
    const bool opens = w.front() == '\'' && w != "'em";  // "'em" is "them", not a quotation
    const bool closes = w.size() >= 2 && w.back() == '\'' && (quoting || opens);
    if (!closes && w.size() >= 4 && w.ends_with("in'")) w.back() = 'g';
    quoting = closes ? false : (quoting || opens);
    // Quotes around a word are not part of it ("'ladder'").
    while (!w.empty() && w.front() == '\'') w.erase(w.begin());
    while (!w.empty() && w.back() == '\'') w.pop_back();
  }
  std::erase_if(words, [](const std::string& w) { return w.empty(); });
  return words;
}

std::vector<CorpusSentence> CommandCorpus() {
  std::vector<CorpusSentence> out;
  // Each frame gets the same total weight whatever the size of its lists,
  // so that long lists of places do not drown the ladders.
  constexpr double kPerFrame = 1000.0;
  // The k-th sentence's closer: none every other turn, else one of the
  // closer words in rotation.
  auto closer_for = [](std::size_t k) {
    const std::size_t turn = k / 3;
    return turn % 2 == 0 ? std::string_view{} : kClosers[1 + (turn / 2) % (kClosers.size() - 1)];
  };
  for (const MoveFrame& f : Frames()) {
    const std::size_t with_things =
        f.verbs.size() * f.directions.size() * (kDeterminers.size() * f.things.size() + f.pronouns.size());
    const double w = kPerFrame / static_cast<double>(std::max<std::size_t>(1, with_things));
    for (const Verb& v : f.verbs) {
      for (std::string_view dir : f.directions) {
        auto add_core = [&](const std::string& core) {
          // Openers and closers rotate instead of multiplying the corpus:
          // every (opener, core) pair still appears across the things.
          const std::size_t k = out.size();
          // "under here" takes no second place word ("under here there").
          const bool placed = core.ends_with(" here") || core.ends_with(" there");
          const std::string_view closer = placed ? std::string_view{} : closer_for(k);
          Add(out, Join({kIngOpeners[k % kIngOpeners.size()], v.ing, core, closer}), w);
          Add(out, Join({kBaseOpeners[k % kBaseOpeners.size()], v.base, core}), w);
        };
        for (std::string_view det : kDeterminers) {
          for (std::string_view thing : f.things) add_core(Join({dir, det, thing}));
        }
        for (std::string_view pronoun : f.pronouns) add_core(Join({dir, pronoun}));
        if (f.bare && !dir.empty()) {
          for (std::string_view opener : kIngOpeners) Add(out, Join({opener, v.ing, dir}), 3.0);
          for (std::string_view opener : kBaseOpeners) Add(out, Join({opener, v.base, dir}), 3.0);
          for (std::string_view closer : kClosers) Add(out, Join({v.ing, dir, closer}), 3.0);
        }
      }
      if (f.bare) {
        for (std::string_view opener : kIngOpeners) Add(out, Join({opener, v.ing}), 1.0);
        for (std::string_view opener : kBaseOpeners) Add(out, Join({opener, v.base}), 1.0);
      }
    }
  }
  AddStatements(out, kPerFrame);
  AddPurposes(out, kPerFrame);
  const std::size_t plain = out.size();
  // Sentences come in pairs (-ing and base form, statement alone and
  // followed): whole pairs are picked, so both forms get sequenced copies.
  for (std::size_t k = 0; k < plain; ++k) {
    if ((k / 2) % kSequencedEvery != 0) continue;
    CorpusSentence sequenced = out[k];
    const auto first = SpeechWords(kSequencers[(k / 2 / kSequencedEvery) % kSequencers.size()]);
    sequenced.words.insert(sequenced.words.begin(), first.begin(), first.end());
    sequenced.weight *= kSequencedWeight;
    out.push_back(std::move(sequenced));
  }
  for (std::string_view idiom : kIdioms) Add(out, std::string(idiom), 20.0);
  for (const std::string& idiom : local::ConstructionIdiomTexts()) Add(out, idiom, 5.0);
  return out;
}

}  // namespace locomem::agent::speech::internal
