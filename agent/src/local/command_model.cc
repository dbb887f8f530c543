#include "command_model.h"

#include <algorithm>

#include "command_text.h"

namespace locomem::agent::local {
namespace {

using C = Concept;

// ---- Reading the classified units -----------------------------------------

/// "down the corridor", "up the hallway": along a surface, not downward.
void ReadDirectionsAlongSurfaces(std::vector<CommandUnit>& units) {
  for (std::size_t i = 0; i < units.size(); ++i) {
    CommandUnit& u = units[i];
    if (!(u.concepts.Has(C::kUp) || u.concepts.Has(C::kDown)) || u.concepts.Has(C::kStairs)) continue;
    std::size_t j = i + 1;
    while (j < units.size() && units[j].concepts.Has(C::kDeterminer)) ++j;
    if (j > i + 1 && j < units.size() && units[j].concepts.Has(C::kGround)) {
      u.concepts.Remove(C::kUp);
      u.concepts.Remove(C::kDown);
      u.concepts.Add(C::kForward);
    }
  }
}

/// Which units a negator covers: the next three, up to a conjunction
/// ("not climbing, just walking").
std::vector<bool> NegationScope(const std::vector<CommandUnit>& units) {
  std::vector<bool> negated(units.size(), false);
  for (std::size_t i = 0; i < units.size(); ++i) {
    if (!units[i].concepts.Has(C::kNegator)) continue;
    for (std::size_t j = i + 1; j < units.size() && j <= i + 3; ++j) {
      if (units[j].concepts.Has(C::kScopeBreak)) break;
      negated[j] = true;
    }
  }
  return negated;
}

class Reader {
 public:
  Reader(const std::vector<CommandUnit>& units, const std::vector<bool>& negated)
      : units_(units), negated_(negated) {}

  /// Index of the first un-negated unit of any of the classes, or -1.
  [[nodiscard]] int Find(const ConceptSet& any) const {
    for (std::size_t i = 0; i < units_.size(); ++i) {
      if (!negated_[i] && units_[i].concepts.Intersects(any)) return static_cast<int>(i);
    }
    return -1;
  }
  [[nodiscard]] int Find(Concept c) const { return Find(ConceptSet{c}); }
  [[nodiscard]] bool Has(Concept c) const { return Find(c) >= 0; }
  [[nodiscard]] bool HasNegated(const ConceptSet& any) const {
    for (std::size_t i = 0; i < units_.size(); ++i) {
      if (negated_[i] && units_[i].concepts.Intersects(any)) return true;
    }
    return false;
  }
  /// A unit of class `b` within `window` units after a unit of any of `a`
  /// (or that unit itself: the phrase "step over").
  [[nodiscard]] int FindAfter(const ConceptSet& a, Concept b, int window) const {
    for (std::size_t i = 0; i < units_.size(); ++i) {
      if (negated_[i] || !units_[i].concepts.Intersects(a)) continue;
      for (std::size_t j = i; j < units_.size() && j <= i + static_cast<std::size_t>(window); ++j) {
        if (!negated_[j] && units_[j].concepts.Has(b)) return static_cast<int>(j);
      }
    }
    return -1;
  }
  /// True when unit `i` is where something goes ("to the bench").
  [[nodiscard]] bool IsDestination(int i) const {
    for (int j = std::max(0, i - 2); j < i; ++j) {
      const CommandUnit& u = units_[static_cast<std::size_t>(j)];
      if (u.text == "to" || u.concepts.Has(C::kDestination)) return true;
    }
    return false;
  }
  [[nodiscard]] const CommandUnit& Unit(int i) const { return units_[static_cast<std::size_t>(i)]; }

 private:
  const std::vector<CommandUnit>& units_;
  const std::vector<bool>& negated_;
};

/// Where each class first occurs (un-negated), -1 when absent.
struct Cues {
  int climb_verb, ascend, descend, walk, move, bend, sit, stand, upright, lower, get_down;
  int up, down, forward, back, off, again;
  int ladder, vertical, construction, stairs, pipe, box, things, thing, overhead, ground, seat;
  int future;
  int over;  ///< the particle (or leap verb) of stepping over something
  bool ladder_named, step_over, climb, postural, ground_named;
};

Cues LocateClasses(const Reader& r) {
  Cues c{};
  c.climb_verb = r.Find(C::kClimb);
  c.ascend = r.Find(C::kAscend);
  c.descend = r.Find(C::kDescend);
  c.walk = r.Find(C::kWalk);
  c.move = r.Find(C::kMove);
  c.bend = r.Find(C::kBend);
  c.sit = r.Find(C::kSit);
  c.stand = r.Find(C::kStand);
  c.upright = r.Find(C::kUpright);
  c.lower = r.Find(C::kLower);
  c.get_down = r.Find(C::kGetDown);
  c.up = r.Find(C::kUp);
  c.down = r.Find(C::kDown);
  c.forward = r.Find(C::kForward);
  c.back = r.Find(C::kBack);
  c.off = r.Find(C::kOff);
  c.again = r.Find(C::kAgain);
  c.ladder = r.Find(C::kLadder);
  c.vertical = r.Find(C::kVerticalLadder);
  c.construction = r.Find(C::kConstructionLadder);
  c.stairs = r.Find(C::kStairs);
  c.pipe = r.Find(C::kPipe);
  c.box = r.Find(C::kBox);
  c.things = r.Find(C::kThings);
  c.thing = r.Find(C::kThing);
  c.overhead = r.Find(ConceptSet{C::kOverhead, C::kUnder});
  c.ground = r.Find(C::kGround);
  c.seat = r.Find(C::kSeat);
  c.future = r.Find(C::kFutureCue);
  c.ladder_named = c.ladder >= 0;
  return c;
}

/// What posture and particle words mean next to a ladder, stairs or a seat.
void ReadAgainstObjects(Cues& c, const Reader& r, const LocalRules& rules) {
  // Said of a ladder or stairs, getting (or lowering oneself) down is
  // coming down them, getting up is going up, and off is down.
  if ((c.ladder_named || c.stairs >= 0) && c.climb_verb < 0) {
    if (!rules.posture_on_objects) return;
    if (c.get_down >= 0 || c.lower >= 0) {
      c.descend = c.get_down >= 0 ? c.get_down : c.lower;
      c.get_down = c.lower = -1;
    } else if (c.stand >= 0 && r.Unit(c.stand).concepts.Has(C::kUp)) {
      c.ascend = c.stand;
      c.stand = -1;
    }
    if (c.down < 0 && c.up < 0 && c.off >= 0) c.down = c.off;
  } else if (rules.up_off_seat && c.seat >= 0 && c.up >= 0 && c.stand < 0 && c.climb_verb < 0) {
    // "up off the bench", "up from the chair": rising from a seat.
    c.stand = c.up;
  }
}

void FindSteppingOver(Cues& c, const Reader& r, const LocalRules& rules) {
  // Stepping over: a leap verb by itself, or a step, walking or movement
  // verb followed by over/across/past; "climbing over the box" too when no
  // ladder or stairs are named.
  c.over = r.FindAfter(ConceptSet{C::kStep, C::kLeap}, C::kOverParticle, 3);
  if (rules.walk_over && c.over < 0)
    c.over = r.FindAfter(ConceptSet{C::kWalk, C::kMove}, C::kOverParticle, 2);
  const int climb_over = !rules.climb_over || c.ladder_named || c.stairs >= 0
                             ? -1
                             : r.FindAfter(ConceptSet{C::kClimb}, C::kOverParticle, 2);
  if (climb_over >= 0) {
    if (c.over < 0) c.over = climb_over;
    c.climb_verb = -1;
  }
  if (c.over < 0) c.over = r.Find(C::kLeap);
  c.step_over = c.over >= 0;
}

/// The summary flags of the cues, and the evidence's flags.
void SetFlags(Cues& c, const Reader& r, CommandEvidence& ev) {
  c.climb = c.climb_verb >= 0 || ((c.ascend >= 0 || c.descend >= 0) && c.stairs < 0);
  c.postural = c.sit >= 0 || c.stand >= 0 || c.upright >= 0 || c.bend >= 0 || c.lower >= 0 || c.get_down >= 0;

  ev.future_tense = c.future >= 0 && r.Has(C::kFutureMarker);
  ev.repeated = c.again >= 0 || c.back >= 0;
  ev.negated = r.HasNegated(
      ConceptSet{C::kClimb, C::kWalk, C::kSit, C::kBend, C::kStand, C::kStep, C::kLeap, C::kMove});
  ev.direction_up = c.up >= 0 || c.ascend >= 0;
  ev.direction_down = c.down >= 0 || c.descend >= 0;
  c.ground_named = c.ground >= 0 && !ev.direction_up && !ev.direction_down;
}

Cues FindCues(const Reader& r, const LocalRules& rules, CommandEvidence& ev) {
  Cues c = LocateClasses(r);
  ReadAgainstObjects(c, r, rules);
  FindSteppingOver(c, r, rules);
  SetFlags(c, r, ev);
  return c;
}

// ---- Rules -----------------------------------------------------------------

/// Mode weights and how specific the wording was: a named object and a
/// specific verb make the command clear; generic verbs ("move", "go",
/// "head") and pronouns make it vague.
struct Scores {
  ModeDist w{};
  double specific = 0.0;
  double generic = 0.0;
};

void Cue(CommandEvidence& ev, const Reader& r, int idx, const char* meaning) {
  if (idx < 0) return;
  std::string c = "'" + r.Unit(idx).text + "' (" + meaning + ")";
  if (std::find(ev.cues.begin(), ev.cues.end(), c) == ev.cues.end()) ev.cues.push_back(std::move(c));
}

/// The ladder, vertical and stair modes of one direction.
struct Vertical {
  int construction, vertical, stairs;
};
Vertical Direction(bool down) {
  return down ? Vertical{kCDwn, kVDwn, kSDsc} : Vertical{kCUp, kVUp, kSAsc};
}

/// Sitting, standing, bending and lowering: postural changes.
void PostureRules(const Cues& c, const Reader& r, const LocalRules& rules, CommandEvidence& ev, Scores& s) {
  ModeDist& w = s.w;
  if (c.sit >= 0) {
    w[kSD] += 3.0;
    Cue(ev, r, c.sit, "sitting verb");
    Cue(ev, r, c.seat, "seat");
    s.specific += 1.0;
  }
  if (c.stand >= 0) {
    w[kSU] += 3.0;
    s.specific += 1.0;
    Cue(ev, r, c.stand, "standing up");
  } else if (c.upright >= 0) {
    // "moving upright": ends a crouch or a sit; still a posture word.
    w[kSU] += 1.6;
    w[kLGN] += 1.0;
    w[kLSN] += 0.4;
    s.generic += 0.5;
    Cue(ev, r, c.upright, "standing up");
  }
  if (c.bend >= 0 || (rules.beneath_low_space && c.overhead >= 0)) {
    w[kLSN] += (c.bend >= 0 ? 3.0 : 1.8);
    Cue(ev, r, c.bend, "bending/crouching under something");
    Cue(ev, r, c.overhead, "low overhead clearance");
    s.specific += 1.0;
  }
  if (c.lower >= 0 && c.sit < 0 && c.bend < 0) {
    // "lowering down": a posture change, sitting or ducking; the words do
    // not say which.
    w[kSD] += 1.5;
    w[kLSN] += 1.2;
    w[kSDsc] += 0.15;
    w[kCDwn] += 0.1;
    w[kVDwn] += 0.1;
    if (c.seat >= 0) w[kSD] += 1.5;
    Cue(ev, r, c.lower, "lowering the body");
    s.generic += 1.0;
  }
  if (c.get_down >= 0 && c.sit < 0 && c.bend < 0 && !c.climb) {
    w[kLSN] += 1.0;
    w[kSD] += 0.8;
    w[kSDsc] += 0.5;
    w[kCDwn] += 0.3;
    w[kVDwn] += 0.3;
    Cue(ev, r, c.get_down, "getting down");
    s.generic += 1.0;
  }
}

/// A seat named without a verb of posture or passage ("grabbing a chair"):
/// sitting down, unless the seat is where the worker is going.
void SeatRule(const Cues& c, const Reader& r, CommandEvidence& ev, Scores& s) {
  if (c.seat < 0 || c.postural || c.climb || c.step_over || r.IsDestination(c.seat)) return;
  s.w[kSD] += (c.walk >= 0 || c.move >= 0) ? 1.0 : 2.2;
  Cue(ev, r, c.seat, "seat");
  s.specific += 0.5;
}

/// Climbing verbs: ladders, or stairs when stairs are named.
void ClimbRules(const Cues& c, const Reader& r, CommandEvidence& ev, Scores& s) {
  ModeDist& w = s.w;
  if (c.climb && c.get_down < 0) {
    const bool down = c.down >= 0 || c.descend >= 0;
    Cue(ev, r, c.climb_verb >= 0 ? c.climb_verb : (c.ascend >= 0 ? c.ascend : c.descend), "climbing verb");
    if (down)
      Cue(ev, r, c.down >= 0 ? c.down : c.descend, "downward");
    else
      Cue(ev, r, c.up, "upward");
    const Vertical m = Direction(down);
    if (c.vertical >= 0 && c.construction < 0) {
      w[m.vertical] += 3.5;
      Cue(ev, r, c.vertical, "vertical/fixed ladder");
      s.specific += 1.5;
    } else if (c.construction >= 0 && c.vertical < 0) {
      w[m.construction] += 3.5;
      Cue(ev, r, c.construction, "construction/A-frame ladder");
      s.specific += 1.5;
    } else if (c.stairs >= 0) {
      w[m.stairs] += 3.0;
      Cue(ev, r, c.stairs, "stairs");
      s.specific += 1.5;
    } else if (c.ladder >= 0) {
      w[m.construction] += 1.5;
      w[m.vertical] += 1.5;
      w[m.stairs] += 0.1;
      Cue(ev, r, c.ladder, "ladder of unnamed type");
      s.specific += 0.7;
    } else {
      // "climbing up/down" with no object: usually a ladder, sometimes stairs.
      w[m.construction] += 1.2;
      w[m.vertical] += 1.2;
      w[m.stairs] += 0.6;
      s.generic += 0.6;
    }
  } else if ((c.ascend >= 0 || c.descend >= 0) && c.stairs >= 0) {
    const bool down = c.descend >= 0;
    w[Direction(down).stairs] += 3.0;
    Cue(ev, r, down ? c.descend : c.ascend, down ? "descending" : "ascending");
    Cue(ev, r, c.stairs, "stairs");
    s.specific += 1.5;
  }
}

/// Stepping over obstacles: what is named decides pipe or box.
void StepOverRules(const Cues& c, const Reader& r, const LocalRules& rules, CommandEvidence& ev, Scores& s) {
  // A named surface means walking on it, unless something on it is named.
  if (!c.step_over || c.climb || (c.ground_named && c.pipe < 0 && c.box < 0)) return;
  ModeDist& w = s.w;
  Cue(ev, r, c.over, "stepping over an obstacle");
  if (c.pipe >= 0 && c.box < 0) {
    w[kSoP] += 3.5;
    Cue(ev, r, c.pipe, "pipe-like obstacle");
    s.specific += 1.5;
  } else if (c.box >= 0 && c.pipe < 0) {
    w[kSoB] += 3.5;
    Cue(ev, r, c.box, "box-like obstacle");
    s.specific += 1.5;
  } else if (c.things >= 0 || (c.thing >= 0 && r.Unit(c.thing).plural)) {
    // Several low obstacles in a row are more often pipes than boxes (the
    // unnamed_obstacles lean; switched off, an even split).
    w[kSoP] += rules.unnamed_obstacles ? 1.6 : 1.45;
    w[kSoB] += rules.unnamed_obstacles ? 1.3 : 1.45;
    Cue(ev, r, c.things >= 0 ? c.things : c.thing, "unnamed obstacles (plural)");
    s.generic += 0.7;
  } else if (c.thing >= 0) {
    w[kSoB] += rules.unnamed_obstacles ? 1.6 : 1.45;
    w[kSoP] += rules.unnamed_obstacles ? 1.3 : 1.45;
    Cue(ev, r, c.thing, "unnamed obstacle (single)");
    s.generic += 0.7;
  } else {
    // "I'm stepping over." — no object at all.
    w[kSoB] += 1.3;
    w[kSoP] += 1.3;
    w[kSDsc] += 0.2;
    w[kLGN] += 0.2;
    s.generic += 1.0;
  }
}

/// Going up or down without a climbing verb, or naming stairs or a ladder
/// without a direction.
void UpDownRules(const Cues& c, const Reader& r, const LocalRules& rules, CommandEvidence& ev, Scores& s) {
  if (c.climb || c.postural || c.step_over) return;
  ModeDist& w = s.w;
  if (ev.direction_up || ev.direction_down) {
    const bool down = ev.direction_down && !ev.direction_up;
    Cue(ev, r, down ? (c.down >= 0 ? c.down : c.descend) : (c.up >= 0 ? c.up : c.ascend),
        down ? "downward" : "upward");
    const Vertical m = Direction(down);
    if (c.stairs >= 0) {
      w[m.stairs] += 3.5;
      Cue(ev, r, c.stairs, "stairs");
      s.specific += 1.5;
    } else if (c.vertical >= 0) {
      w[m.vertical] += 3.0;
      Cue(ev, r, c.vertical, "vertical ladder");
      s.specific += 1.2;
    } else if (c.construction >= 0) {
      w[m.construction] += 3.0;
      Cue(ev, r, c.construction, "construction ladder");
      s.specific += 1.2;
    } else if (c.ladder >= 0) {
      w[m.construction] += 1.5;
      w[m.vertical] += 1.5;
      Cue(ev, r, c.ladder, "ladder");
      s.specific += 0.7;
    } else {
      // Walking verbs with a direction: stairs first, ladders possible
      // (stairs_first; switched off, the same mass split evenly).
      const double stairs = rules.stairs_first ? 1.4 : 2.8 / 3;
      w[m.stairs] += stairs;
      w[m.construction] += (2.8 - stairs) / 2;
      w[m.vertical] += (2.8 - stairs) / 2;
      s.generic += 1.2;
    }
  } else if (c.stairs >= 0) {
    w[kSAsc] += 1.2;
    w[kSDsc] += 1.2;
    Cue(ev, r, c.stairs, "stairs, direction not said");
    s.specific += 0.5;
  } else if (c.ladder_named) {
    // A ladder without a direction ("get on the stepladder"): usually the
    // start of a climb up.
    const bool constr = c.construction >= 0 && c.vertical < 0;
    const bool vert = c.vertical >= 0 && c.construction < 0;
    w[kCUp] += vert ? 0.2 : (constr ? 1.8 : 0.8);
    w[kVUp] += constr ? 0.2 : (vert ? 1.8 : 0.8);
    w[kCDwn] += vert ? 0.05 : (constr ? 0.5 : 0.4);
    w[kVDwn] += constr ? 0.05 : (vert ? 0.5 : 0.4);
    Cue(ev, r, c.ladder, "ladder, direction not said");
    if (constr) Cue(ev, r, c.construction, "construction/A-frame ladder");
    if (vert) Cue(ev, r, c.vertical, "vertical/fixed ladder");
    s.specific += 0.5;
  }
}

/// Walking on level ground: when nothing else is said, or a surface is named.
void LevelWalkingRules(const Cues& c, const Reader& r, const LocalRules& rules, CommandEvidence& ev,
                       Scores& s) {
  // Passing beneath something ("going under this low ceiling", "walking
  // underneath the beams") is a low-space passage even without a bending
  // verb: the movement verb then says how, not where.
  const bool beneath = rules.beneath_low_space && c.overhead >= 0;
  const bool any_mode_cue = c.climb || c.postural || c.step_over || beneath || ev.direction_up ||
                            ev.direction_down || c.stairs >= 0 || c.ladder_named;
  if (any_mode_cue && !c.ground_named) return;
  ModeDist& w = s.w;
  if (c.walk >= 0) {
    w[kLGN] += 3.0;
    // Walking is the gait of the floor: stepping over what lies on it is
    // still "walking" to a worker, climbing or sitting is not.
    if (rules.walking_gait) {
      w[kSoB] += 0.15;
      w[kSoP] += 0.15;
    }
    Cue(ev, r, c.walk, "walking verb");
    s.specific += 1.0;
  } else if (c.move >= 0) {
    w[kLGN] += 2.2;
    Cue(ev, r, c.move, "generic movement verb");
    s.generic += 1.0;
  }
  Cue(ev, r, c.forward, "forward");
  Cue(ev, r, c.back, "going back");
  if (c.ground_named) {
    w[kLGN] += 1.5;
    Cue(ev, r, c.ground, "level surface");
    s.specific += 1.0;
  }
}

/// The background, the distribution, vagueness and the intent sentence.
void Finish(const Cues& c, Scores& s, CommandEvidence& ev) {
  ModeDist& w = s.w;
  // Background: anything is possible, level walking is the most common.
  ModeDist base{};
  base.fill(0.06);
  base[kLGN] = 0.35;
  double mass = 0.0;
  for (double v : w) mass += v;
  // Nothing recognisable ("okay", "here we go"): the background alone.
  if (mass <= 0.0) s.generic += 1.5;
  for (int i = 0; i < kModeCount; ++i) w[i] += base[i];
  Normalise(w);
  ev.probabilities = w;
  ev.names_object = c.ladder >= 0 || c.vertical >= 0 || c.construction >= 0 || c.stairs >= 0 || c.pipe >= 0 ||
                    c.box >= 0 || c.seat >= 0 || c.overhead >= 0;
  // Vagueness: spread of the distribution plus generic wording, minus specificity.
  double vague = 0.15 + 0.55 * NormalisedEntropy(w) + 0.12 * s.generic - 0.10 * s.specific;
  if (c.things >= 0 || c.thing >= 0) vague += 0.05;
  ev.vagueness = std::clamp(vague, 0.02, 0.98);
  const int top = ArgMax(w);
  ev.intent = std::string(ev.future_tense ? "Intends to start " : "Reports ") +
              std::string(ModeName(ModeAt(top))) +
              (w[top] < 0.5 ? " (uncertain: " + DescribeTop(w) + ")" : "");
}

}  // namespace

CommandModel::CommandModel() : CommandModel(CommandLexicon::Options{}) {}

CommandModel::CommandModel(CommandLexicon::Options options)
    : CommandModel(std::move(options), LocalRules{}) {}

CommandModel::CommandModel(CommandLexicon::Options options, const LocalRules& rules)
    : lexicon_(std::move(options)), rules_(rules) {}

CommandEvidence CommandModel::Understand(std::string_view command) const {
  std::vector<CommandUnit> units = lexicon_.Annotate(TokeniseCommand(command));
  if (rules_.along_surfaces) ReadDirectionsAlongSurfaces(units);
  const std::vector<bool> negated =
      rules_.negation ? NegationScope(units) : std::vector<bool>(units.size(), false);
  const Reader r(units, negated);
  CommandEvidence ev;
  const Cues cues = FindCues(r, rules_, ev);
  Scores s;
  s.w.fill(0.0);
  PostureRules(cues, r, rules_, ev, s);
  if (rules_.seat_alone) SeatRule(cues, r, ev, s);
  ClimbRules(cues, r, ev, s);
  StepOverRules(cues, r, rules_, ev, s);
  UpDownRules(cues, r, rules_, ev, s);
  LevelWalkingRules(cues, r, rules_, ev, s);
  Cue(ev, r, cues.again, "repetition");
  Finish(cues, s, ev);
  return ev;
}

}  // namespace locomem::agent::local
