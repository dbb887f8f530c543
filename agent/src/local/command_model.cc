#include "command_model.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <span>
#include <string>

namespace locomem::agent::local {
namespace {

// ---- Tokenisation --------------------------------------------------------

std::vector<std::string> Tokenise(std::string_view text) {
  std::string s;
  s.reserve(text.size() + 8);
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || ch == '\'' || ch == '-') {
      s.push_back(static_cast<char>(std::tolower(c)));
    } else if (c >= 0x80) {
      // UTF-8 right single quote (U+2019, E2 80 99) is folded to an apostrophe
      // by the caller-independent rule below; other bytes separate words.
      s.push_back(static_cast<char>(c));
    } else {
      s.push_back(' ');
    }
  }
  // Fold U+2019 to '.
  std::string folded;
  folded.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i + 2 < s.size() && static_cast<unsigned char>(s[i]) == 0xE2 &&
        static_cast<unsigned char>(s[i + 1]) == 0x80 && static_cast<unsigned char>(s[i + 2]) == 0x99) {
      folded.push_back('\'');
      i += 2;
    } else if (static_cast<unsigned char>(s[i]) >= 0x80) {
      folded.push_back(' ');
    } else {
      folded.push_back(s[i]);
    }
  }
  std::vector<std::string> raw;
  std::string cur;
  for (char ch : folded + " ") {
    if (ch == ' ') {
      if (!cur.empty()) raw.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  // Contractions and informal spellings of spoken English.
  std::vector<std::string> out;
  auto push = [&](std::initializer_list<const char*> words) {
    for (const char* w : words) out.emplace_back(w);
  };
  for (std::string w : raw) {
    while (!w.empty() && (w.front() == '\'' || w.front() == '-')) w.erase(w.begin());
    while (!w.empty() && (w.back() == '\'' || w.back() == '-')) w.pop_back();
    if (w.empty()) continue;
    if (w == "i'm" || w == "im")
      push({"i", "am"});
    else if (w == "i'll" || w == "ill")
      push({"i", "will"});
    else if (w == "we'll")
      push({"we", "will"});
    else if (w == "wanna")
      push({"want", "to"});
    else if (w == "gonna")
      push({"going", "to"});
    else if (w == "gotta")
      push({"got", "to"});
    else if (w == "lemme")
      push({"let", "me"});
    else if (w == "won't")
      push({"will", "not"});
    else if (w == "can't" || w == "cannot")
      push({"can", "not"});
    else if (w == "don't")
      push({"do", "not"});
    else if (w == "there's")
      push({"there", "is"});
    else if (w == "it's")
      push({"it", "is"});
    else if (w == "let's")
      push({"let", "us"});
    else if (w.size() > 3 && w.ends_with("n't")) {
      out.push_back(w.substr(0, w.size() - 3));
      out.emplace_back("not");
    } else if (w.size() > 2 && w.ends_with("'s")) {
      out.push_back(w.substr(0, w.size() - 2));
    } else if (w.size() > 3 && w.ends_with("in") &&
               (w == "goin" || w == "movin" || w == "walkin" || w == "climbin" || w == "headin" ||
                w == "steppin" || w == "comin" || w == "gettin" || w == "bendin")) {
      out.push_back(w + "g");
    } else if (w == "a-shaped" || w == "a-frame" || w == "aframe") {
      out.emplace_back("a-frame");
    } else {
      out.push_back(w);
    }
  }
  // "a shaped" / "a frame" spoken as two words.
  std::vector<std::string> merged;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i] == "a" && i + 1 < out.size() && (out[i + 1] == "shaped" || out[i + 1] == "frame")) {
      merged.emplace_back("a-frame");
      ++i;
    } else {
      merged.push_back(out[i]);
    }
  }
  return merged;
}

// ---- Word classes --------------------------------------------------------

using Words = std::span<const std::string_view>;
using WordList = std::initializer_list<std::string_view>;

/// View of an inline list; valid until the end of the full expression.
Words L(WordList l) {
  return Words(l.begin(), l.size());
}

bool In(std::string_view w, Words set) {
  return std::find(set.begin(), set.end(), w) != set.end();
}

constexpr std::string_view kClimbArr[] = {"climb",    "climbing",   "climbs", "climbed",
                                          "clamber",  "clambering", "scale",  "scaling",
                                          "scramble", "scrambling", "mount",  "mounting"};
constexpr Words kClimb{kClimbArr};
constexpr std::string_view kAscendArr[] = {"ascend", "ascending", "ascends", "ascent"};
constexpr Words kAscend{kAscendArr};
constexpr std::string_view kDescendArr[] = {"descend", "descending", "descends", "descent"};
constexpr Words kDescend{kDescendArr};
constexpr std::string_view kWalkArr[] = {"walk",      "walking", "walks",  "walked", "stroll",
                                         "strolling", "pace",    "pacing", "march",  "marching",
                                         "run",       "running", "jog",    "jogging"};
constexpr Words kWalk{kWalkArr};
constexpr std::string_view kGenericMoveArr[] = {
    "move",     "moving",     "go",   "going",   "head",   "heading",   "continue", "continuing",
    "proceed",  "proceeding", "keep", "keeping", "travel", "traveling", "come",     "coming",
    "make",     "making",     "get",  "getting", "carry",  "carrying",  "advance",  "advancing",
    "navigate", "navigating", "pass", "passing", "take",   "taking",    "back"};
constexpr Words kGenericMove{kGenericMoveArr};
constexpr std::string_view kStepVerbArr[] = {"step",       "stepping", "stepped",  "hop",     "hopping",
                                             "jump",       "jumping",  "leap",     "leaping", "straddle",
                                             "straddling", "cross",    "crossing", "clear",   "clearing",
                                             "hurdle",     "hurdling", "vault",    "vaulting"};
constexpr Words kStepVerb{kStepVerbArr};
constexpr std::string_view kOverParticleArr[] = {"over", "across", "past", "atop"};
constexpr Words kOverParticle{kOverParticleArr};
constexpr std::string_view kBendArr[] = {"bend",      "bending",  "bent",     "crouch",   "crouching",
                                         "duck",      "ducking",  "stoop",    "stooping", "squat",
                                         "squatting", "crawl",    "crawling", "hunch",    "hunching",
                                         "kneel",     "kneeling", "limbo",    "squeeze",  "squeezing"};
constexpr Words kBend{kBendArr};
constexpr std::string_view kSitArr[] = {"sit", "sitting", "sat", "seated", "perch", "perching"};
constexpr Words kSit{kSitArr};
constexpr std::string_view kStandArr[] = {"stand", "standing", "stood",      "upright",
                                          "rise",  "rising",   "straighten", "straightening"};
constexpr Words kStand{kStandArr};
constexpr std::string_view kLowerArr[] = {"lower", "lowering", "lowered", "drop", "dropping"};
constexpr Words kLower{kLowerArr};
constexpr std::string_view kUpArr[] = {"up",     "upward", "upwards", "upstairs", "top",
                                       "higher", "above",  "uphill",  "upper"};
constexpr Words kUp{kUpArr};
constexpr std::string_view kDownArr[] = {"down",  "downward", "downwards", "downstairs",
                                         "below", "bottom",   "downhill"};
constexpr Words kDown{kDownArr};
constexpr std::string_view kForwardArr[] = {"forward", "forwards", "ahead",  "straight", "along",
                                            "onward",  "onwards",  "around", "through",  "on"};
constexpr Words kForward{kForwardArr};
constexpr std::string_view kBackDirArr[] = {"back", "backward", "backwards", "return", "returning"};
constexpr Words kBackDir{kBackDirArr};
constexpr std::string_view kAgainArr[] = {"again", "another", "more", "repeat"};
constexpr Words kAgain{kAgainArr};
constexpr std::string_view kLadderArr[] = {"ladder", "ladders", "rung", "rungs"};
constexpr Words kLadder{kLadderArr};
constexpr std::string_view kVerticalArr[] = {"vertical", "fixed", "cage", "caged", "wall-mounted"};
constexpr Words kVertical{kVerticalArr};
constexpr std::string_view kConstructionArr[] = {"construction", "a-frame", "stepladder", "step-ladder",
                                                 "folding",      "trestle", "leaning"};
constexpr Words kConstruction{kConstructionArr};
constexpr std::string_view kStairsArr[] = {"stair", "stairs", "staircase", "stairway",  "stairwell",
                                           "steps", "flight", "upstairs",  "downstairs"};
constexpr Words kStairs{kStairsArr};
constexpr std::string_view kPipeArr[] = {"pipe",    "pipes",    "pipeline", "tube",  "tubes", "tubing",
                                         "conduit", "conduits", "hose",     "hoses", "cable", "cables",
                                         "duct",    "rod",      "rods",     "pole",  "poles"};
constexpr Words kPipe{kPipeArr};
constexpr std::string_view kBoxArr[] = {"box",     "boxes",   "crate",     "crates",  "carton",
                                        "cartons", "package", "block",     "blocks",  "bin",
                                        "bucket",  "case",    "container", "toolbox", "pallet"};
constexpr Words kBox{kBoxArr};
constexpr std::string_view kGenericPluralArr[] = {"these",     "those", "them",   "things",
                                                  "obstacles", "stuff", "objects"};
constexpr Words kGenericPlural{kGenericPluralArr};
constexpr std::string_view kGenericSingleArr[] = {"obstacle", "something", "thing",  "it",  "one",
                                                  "object",   "that",      "debris", "this"};
constexpr Words kGenericSingle{kGenericSingleArr};
constexpr std::string_view kOverheadArr[] = {"overhead", "beam",      "beams",      "ceiling",
                                             "low",      "clearance", "under",      "underneath",
                                             "beneath",  "tunnel",    "crawlspace", "head"};
constexpr Words kOverhead{kOverheadArr};
constexpr std::string_view kGroundArr[] = {"ground",    "floor", "grate",    "grating", "platform",
                                           "mezzanine", "deck",  "corridor", "hallway", "walkway",
                                           "path",      "level", "flat",     "aisle",   "catwalk"};
constexpr Words kGround{kGroundArr};
constexpr std::string_view kSeatArr[] = {"chair", "bench", "seat", "stool", "inspect", "rest"};
constexpr Words kSeat{kSeatArr};
constexpr std::string_view kFutureArr[] = {"will", "want",  "going", "about", "gonna", "plan",  "planning",
                                           "let",  "shall", "need",  "got",   "try",   "trying"};
constexpr Words kFuture{kFutureArr};
constexpr std::string_view kNegatorArr[] = {"not", "no", "never", "stop", "without", "instead"};
constexpr Words kNegator{kNegatorArr};

struct Parsed {
  std::vector<std::string> tokens;
  std::vector<bool> negated;  // token lies in the scope of a negator
};

Parsed Parse(std::string_view command) {
  Parsed p;
  p.tokens = Tokenise(command);
  p.negated.assign(p.tokens.size(), false);
  for (std::size_t i = 0; i < p.tokens.size(); ++i) {
    if (!In(p.tokens[i], kNegator)) continue;
    // Scope: the next three words, stopped by a conjunction.
    for (std::size_t j = i + 1; j < p.tokens.size() && j <= i + 3; ++j) {
      if (p.tokens[j] == "but" || p.tokens[j] == "and" || p.tokens[j] == "just" || p.tokens[j] == "so") break;
      p.negated[j] = true;
    }
  }
  return p;
}

// ---- Rules ---------------------------------------------------------------

class Reader {
 public:
  explicit Reader(const Parsed& p) : p_(p) {}
  /// Index of the first un-negated token of the class, or -1.
  int Find(Words set) const {
    for (std::size_t i = 0; i < p_.tokens.size(); ++i) {
      if (!p_.negated[i] && In(p_.tokens[i], set)) return static_cast<int>(i);
    }
    return -1;
  }
  bool Has(Words set) const { return Find(set) >= 0; }
  bool HasNegated(Words set) const {
    for (std::size_t i = 0; i < p_.tokens.size(); ++i) {
      if (p_.negated[i] && In(p_.tokens[i], set)) return true;
    }
    return false;
  }
  /// A token of `b` within `window` words after a token of `a`.
  int FindAfter(Words a, Words b, int window) const {
    for (std::size_t i = 0; i < p_.tokens.size(); ++i) {
      if (p_.negated[i] || !In(p_.tokens[i], a)) continue;
      for (std::size_t j = i + 1; j < p_.tokens.size() && j <= i + static_cast<std::size_t>(window); ++j) {
        if (!p_.negated[j] && In(p_.tokens[j], b)) return static_cast<int>(j);
      }
    }
    return -1;
  }
  const std::string& Tok(int i) const { return p_.tokens[static_cast<std::size_t>(i)]; }

 private:
  const Parsed& p_;
};

void Cue(CommandEvidence& ev, const Reader& r, int idx, const char* meaning) {
  if (idx < 0) return;
  std::string c = "'" + r.Tok(idx) + "' (" + meaning + ")";
  if (std::find(ev.cues.begin(), ev.cues.end(), c) == ev.cues.end()) ev.cues.push_back(std::move(c));
}

}  // namespace

CommandEvidence UnderstandCommand(std::string_view command) {
  const Parsed parsed = Parse(command);
  const Reader r(parsed);
  CommandEvidence ev;
  ModeDist w{};
  w.fill(0.0);

  const int i_climb = r.Find(kClimb);
  const int i_ascend = r.Find(kAscend);
  const int i_descend = r.Find(kDescend);
  const int i_walk = r.Find(kWalk);
  const int i_move = r.Find(kGenericMove);
  const int i_bend = r.Find(kBend);
  const int i_sit = r.Find(kSit);
  const int i_stand = r.Find(kStand);
  const int i_lower = r.Find(kLower);
  const int i_up = r.Find(kUp);
  const int i_down = r.Find(kDown);
  const int i_fwd = r.Find(kForward);
  const int i_back = r.Find(kBackDir);
  const int i_again = r.Find(kAgain);
  const int i_ladder = r.Find(kLadder);
  const int i_vert = r.Find(kVertical);
  const int i_constr = r.Find(kConstruction);
  const int i_stairs = r.Find(kStairs);
  const int i_pipe = r.Find(kPipe);
  const int i_box = r.Find(kBox);
  const int i_plural = r.Find(kGenericPlural);
  const int i_single = r.Find(kGenericSingle);
  const int i_overhead = r.Find(kOverhead);
  const int i_ground = r.Find(kGround);
  const int i_seat = r.Find(kSeat);
  const int i_future = r.Find(kFuture);
  // Words that are ladders by themselves; "construction" or "vertical" alone
  // ("construction site") are not.
  const int i_ladder_word = r.Find(L({"stepladder", "step-ladder", "a-frame"}));
  const bool ladder_named = i_ladder >= 0 || i_ladder_word >= 0;
  // "get up" = stand; "get down" = lower oneself (or descend).
  const int i_get_up = r.FindAfter(L({"get", "getting", "got"}), L({"up"}), 1);
  const int i_get_down = r.FindAfter(L({"get", "getting", "got"}), L({"down"}), 1);
  // Stepping over: a step/hop verb, or any movement verb followed by over/across/past.
  int i_over = r.FindAfter(kStepVerb, kOverParticle, 3);
  if (i_over < 0) i_over = r.FindAfter(kWalk, kOverParticle, 2);
  if (i_over < 0) i_over = r.FindAfter(kGenericMove, kOverParticle, 2);
  const int i_stepverb = r.Find(L({"hop", "hopping", "jump", "jumping", "leap", "leaping", "straddle",
                                   "straddling", "hurdle", "hurdling", "vault", "vaulting"}));
  const bool step_over = i_over >= 0 || i_stepverb >= 0;
  // "step up"/"step down" onto stairs is a stair cue, handled below via direction.

  ev.future_tense = i_future >= 0 && r.Has(L({"will", "to", "about", "shall"}));
  ev.repeated = i_again >= 0 || i_back >= 0;
  ev.negated = r.HasNegated(kClimb) || r.HasNegated(kWalk) || r.HasNegated(kSit) || r.HasNegated(kBend) ||
               r.HasNegated(kStand) || r.HasNegated(kStepVerb) || r.HasNegated(kGenericMove);
  ev.direction_up = i_up >= 0 || i_ascend >= 0;
  ev.direction_down = i_down >= 0 || i_descend >= 0;
  const bool ground_named = i_ground >= 0 && !ev.direction_up && !ev.direction_down;

  // Specificity of what was said: a named object and a specific verb make the
  // command clear; generic verbs ("move", "go", "head") and pronouns are vague.
  double specific = 0.0;
  double generic = 0.0;

  // ---- Sitting / standing / bending (postural changes) ----
  if (i_sit >= 0) {
    w[kSD] += 3.0;
    Cue(ev, r, i_sit, "sitting verb");
    if (i_seat >= 0) Cue(ev, r, i_seat, "seat/inspection");
    specific += 1.0;
  }
  if (i_stand >= 0 || i_get_up >= 0) {
    const bool upright_only = i_stand >= 0 && (r.Tok(i_stand) == "upright") && i_get_up < 0;
    if (upright_only) {
      // "moving upright": ends a crouch or a sit; still a posture word.
      w[kSU] += 1.6;
      w[kLGN] += 1.0;
      w[kLSN] += 0.4;
      generic += 0.5;
    } else {
      w[kSU] += 3.0;
      specific += 1.0;
    }
    Cue(ev, r, i_stand >= 0 ? i_stand : i_get_up, "standing up");
  }
  if (i_bend >= 0 || (i_overhead >= 0 && r.Tok(i_overhead) != "head")) {
    w[kLSN] += (i_bend >= 0 ? 3.0 : 1.8);
    Cue(ev, r, i_bend, "bending/crouching under something");
    if (i_overhead >= 0) Cue(ev, r, i_overhead, "low overhead clearance");
    specific += 1.0;
  }
  if (i_lower >= 0 && i_sit < 0 && i_bend < 0) {
    // "lowering down": a posture change, sitting or ducking; the words do
    // not say which.
    w[kSD] += 1.5;
    w[kLSN] += 1.2;
    w[kSDsc] += 0.15;
    w[kCDwn] += 0.1;
    w[kVDwn] += 0.1;
    if (i_seat >= 0) w[kSD] += 1.5;
    Cue(ev, r, i_lower, "lowering the body");
    generic += 1.0;
  }
  if (i_get_down >= 0 && i_sit < 0 && i_bend < 0 && i_climb < 0) {
    w[kLSN] += 1.0;
    w[kSD] += 0.8;
    w[kSDsc] += 0.5;
    w[kCDwn] += 0.3;
    w[kVDwn] += 0.3;
    Cue(ev, r, i_get_down, "getting down");
    generic += 1.0;
  }

  // ---- Climbing (ladders, or stairs when stairs are named) ----
  const bool climb = i_climb >= 0 || ((i_ascend >= 0 || i_descend >= 0) && i_stairs < 0);
  if (climb && i_get_down < 0) {
    const bool down = i_down >= 0 || i_descend >= 0;
    Cue(ev, r, i_climb >= 0 ? i_climb : (i_ascend >= 0 ? i_ascend : i_descend), "climbing verb");
    if (down)
      Cue(ev, r, i_down >= 0 ? i_down : i_descend, "downward");
    else if (i_up >= 0)
      Cue(ev, r, i_up, "upward");
    const int c = down ? kCDwn : kCUp;
    const int v = down ? kVDwn : kVUp;
    const int s = down ? kSDsc : kSAsc;
    if (i_vert >= 0 && i_constr < 0) {
      w[v] += 3.5;
      Cue(ev, r, i_vert, "vertical/fixed ladder");
      specific += 1.5;
    } else if (i_constr >= 0 && i_vert < 0) {
      w[c] += 3.5;
      Cue(ev, r, i_constr, "construction/A-frame ladder");
      specific += 1.5;
    } else if (i_stairs >= 0) {
      w[s] += 3.0;
      Cue(ev, r, i_stairs, "stairs");
      specific += 1.5;
    } else if (i_ladder >= 0) {
      w[c] += 1.5;
      w[v] += 1.5;
      w[s] += 0.1;
      Cue(ev, r, i_ladder, "ladder of unnamed type");
      specific += 0.7;
    } else {
      // "climbing up/down" with no object: usually a ladder, sometimes stairs.
      w[c] += 1.2;
      w[v] += 1.2;
      w[s] += 0.6;
      generic += 0.6;
    }
  } else if ((i_ascend >= 0 || i_descend >= 0) && i_stairs >= 0) {
    const bool down = i_descend >= 0;
    w[down ? kSDsc : kSAsc] += 3.0;
    Cue(ev, r, down ? i_descend : i_ascend, down ? "descending" : "ascending");
    Cue(ev, r, i_stairs, "stairs");
    specific += 1.5;
  }

  // ---- Stepping over obstacles ----
  if (step_over && !climb && !ground_named) {
    Cue(ev, r, i_over >= 0 ? i_over : i_stepverb, "stepping over an obstacle");
    if (i_pipe >= 0 && i_box < 0) {
      w[kSoP] += 3.5;
      Cue(ev, r, i_pipe, "pipe-like obstacle");
      specific += 1.5;
    } else if (i_box >= 0 && i_pipe < 0) {
      w[kSoB] += 3.5;
      Cue(ev, r, i_box, "box-like obstacle");
      specific += 1.5;
    } else if (i_plural >= 0) {
      // Several low obstacles in a row are more often pipes than boxes.
      w[kSoP] += 1.6;
      w[kSoB] += 1.3;
      Cue(ev, r, i_plural, "unnamed obstacles (plural)");
      generic += 0.7;
    } else if (i_single >= 0) {
      w[kSoB] += 1.6;
      w[kSoP] += 1.3;
      Cue(ev, r, i_single, "unnamed obstacle (single)");
      generic += 0.7;
    } else {
      // "I'm stepping over." — no object at all.
      w[kSoB] += 1.3;
      w[kSoP] += 1.3;
      w[kSDsc] += 0.2;
      w[kLGN] += 0.2;
      generic += 1.0;
    }
  }

  // ---- Going up / down without climbing (stairs or ladders) ----
  const bool postural =
      i_sit >= 0 || i_stand >= 0 || i_bend >= 0 || i_lower >= 0 || i_get_up >= 0 || i_get_down >= 0;
  if (!climb && !postural && !step_over && (ev.direction_up || ev.direction_down)) {
    const bool down = ev.direction_down && !ev.direction_up;
    const int dir_idx = down ? (i_down >= 0 ? i_down : i_descend) : (i_up >= 0 ? i_up : i_ascend);
    Cue(ev, r, dir_idx, down ? "downward" : "upward");
    const int c = down ? kCDwn : kCUp;
    const int v = down ? kVDwn : kVUp;
    const int s = down ? kSDsc : kSAsc;
    if (i_stairs >= 0) {
      w[s] += 3.5;
      Cue(ev, r, i_stairs, "stairs");
      specific += 1.5;
    } else if (i_vert >= 0) {
      w[v] += 3.0;
      Cue(ev, r, i_vert, "vertical ladder");
      specific += 1.2;
    } else if (i_constr >= 0) {
      w[c] += 3.0;
      Cue(ev, r, i_constr, "construction ladder");
      specific += 1.2;
    } else if (i_ladder >= 0) {
      w[c] += 1.5;
      w[v] += 1.5;
      Cue(ev, r, i_ladder, "ladder");
      specific += 0.7;
    } else {
      // Walking verbs with a direction: stairs first, ladders possible.
      w[s] += 1.4;
      w[c] += 0.7;
      w[v] += 0.7;
      if (!down && r.Has(L({"straight"}))) w[kSU] += 0.6;
      generic += 1.2;
    }
  } else if (!climb && !postural && !step_over && i_stairs >= 0) {
    w[kSAsc] += 1.2;
    w[kSDsc] += 1.2;
    Cue(ev, r, i_stairs, "stairs, direction not said");
    specific += 0.5;
  } else if (!climb && !postural && !step_over && ladder_named) {
    // A ladder without a direction ("get on the stepladder"): usually the
    // start of a climb up.
    const bool constr = i_constr >= 0 && i_vert < 0;
    const bool vert = i_vert >= 0 && i_constr < 0;
    w[kCUp] += vert ? 0.2 : (constr ? 1.8 : 0.8);
    w[kVUp] += constr ? 0.2 : (vert ? 1.8 : 0.8);
    w[kCDwn] += vert ? 0.05 : (constr ? 0.5 : 0.4);
    w[kVDwn] += constr ? 0.05 : (vert ? 0.5 : 0.4);
    Cue(ev, r, i_ladder >= 0 ? i_ladder : i_ladder_word, "ladder, direction not said");
    if (constr) Cue(ev, r, i_constr, "construction/A-frame ladder");
    if (vert) Cue(ev, r, i_vert, "vertical/fixed ladder");
    specific += 0.5;
  }

  // ---- Walking on level ground ----
  // Passing beneath something ("going under this low ceiling", "walking
  // underneath the beams") is a low-space passage even without a bending
  // verb: the movement verb then says how, not where.
  const bool passing_under = i_overhead >= 0 && r.Tok(i_overhead) != "head";
  const bool any_mode_cue = climb || postural || step_over || passing_under || ev.direction_up ||
                            ev.direction_down || i_stairs >= 0 || ladder_named;
  if (!any_mode_cue || ground_named) {
    if (i_walk >= 0) {
      w[kLGN] += 3.0;
      // Walking is the gait of the floor: stepping over what lies on it is
      // still "walking" to a worker, climbing or sitting is not.
      w[kSoB] += 0.15;
      w[kSoP] += 0.15;
      Cue(ev, r, i_walk, "walking verb");
      specific += 1.0;
    } else if (i_move >= 0) {
      w[kLGN] += 2.2;
      Cue(ev, r, i_move, "generic movement verb");
      generic += 1.0;
    }
    if (i_fwd >= 0) Cue(ev, r, i_fwd, "forward");
    if (i_back >= 0) Cue(ev, r, i_back, "going back");
    if (ground_named) {
      w[kLGN] += 1.5;
      Cue(ev, r, i_ground, "level surface");
      specific += 1.0;
    }
  }
  if (i_again >= 0) Cue(ev, r, i_again, "repetition");

  // Background: anything is possible, level walking is the most common.
  ModeDist base{};
  base.fill(0.06);
  base[kLGN] = 0.35;
  double mass = 0.0;
  for (double v : w) mass += v;
  if (mass <= 0.0) {
    // Nothing recognisable ("okay", "here we go"): the background alone.
    generic += 1.5;
  }
  for (int i = 0; i < kModeCount; ++i) w[i] += base[i];
  Normalise(w);
  ev.probabilities = w;
  ev.names_object = i_ladder >= 0 || i_vert >= 0 || i_constr >= 0 || i_stairs >= 0 || i_pipe >= 0 ||
                    i_box >= 0 || i_seat >= 0 || (i_overhead >= 0 && r.Tok(i_overhead) != "head");

  // Vagueness: spread of the distribution plus generic wording, minus specificity.
  const double h = NormalisedEntropy(w);
  double vague = 0.15 + 0.55 * h + 0.12 * generic - 0.10 * specific;
  if (i_plural >= 0 || i_single >= 0) vague += 0.05;
  ev.vagueness = std::clamp(vague, 0.02, 0.98);

  const int top = ArgMax(w);
  ev.intent = std::string(ev.future_tense ? "Intends to start " : "Reports ") +
              std::string(ModeName(ModeAt(top))) +
              (w[top] < 0.5 ? " (uncertain: " + DescribeTop(w) + ")" : "");
  return ev;
}

}  // namespace locomem::agent::local
