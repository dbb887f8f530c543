// Internal: the concept classes the command model reasons with.
//
// A word (or a multi-word phrase) of a command is mapped to a set of these
// classes by the command lexicon (command_lexicon.h): content words through
// WordNet, idioms through the construction phrase table, and the closed
// classes of grammar (directions, negators, pronouns, tense markers) through
// fixed lists. The rules of the command model only ever look at classes.
#pragma once

#include <bitset>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string_view>

namespace locomem::agent::local {

enum class Concept : std::size_t {
  // Verbs of locomotion and posture.
  kClimb,    ///< climb, clamber, scale, shin up: a ladder (or stairs when named)
  kAscend,   ///< ascend, go up
  kDescend,  ///< descend, come down
  kWalk,     ///< the gait of the floor: walk, stroll, march, trudge, run
  kMove,     ///< generic travel: go, move, head, proceed, come
  kStep,     ///< step, cross, stride: stepping over only with a particle
  kLeap,     ///< hop, jump, leap, vault, straddle: over something by itself
  kBend,     ///< bend, crouch, stoop, duck, squat, crawl, kneel
  kSit,      ///< sit, take a seat, perch
  kStand,    ///< stand up, get up, rise to one's feet
  kLower,    ///< lower oneself, drop down: sitting or ducking, unsaid which
  kGetDown,  ///< "get down": lower oneself, or come down from something
  kUpright,  ///< "upright": ends a crouch or a sit
  // Things named.
  kLadder,              ///< any ladder, rungs
  kVerticalLadder,      ///< fixed, caged, cat ladder
  kConstructionLadder,  ///< A-frame, stepladder, trestle: a free-standing one
  kStairs,              ///< stairs, staircase, flight, steps
  kPipe,                ///< pipe, hose, cable, conduit, duct, tubing
  kBox,                 ///< box, crate, carton, container, pallet
  kOverhead,            ///< ceiling, beam, girder, crawl space, low opening
  kGround,              ///< floor, ground, platform, walkway, corridor
  kSeat,                ///< chair, bench, stool, seat
  kThing,               ///< obstacle, object, something, this one
  kThings,              ///< these, those, obstacles, stuff
  // Grammar.
  kUp,            ///< up, upward, upstairs, topside
  kDown,          ///< down, downward, downstairs, below
  kForward,       ///< forward, ahead, along, on
  kBack,          ///< back, backward, return
  kOff,           ///< off: down, when said of a ladder or stairs
  kOverParticle,  ///< over, across, past, atop
  kUnder,         ///< under, underneath, beneath
  kAgain,         ///< again, another, more
  kFutureCue,     ///< will, want, going, about, plan, try, let
  kFutureMarker,  ///< will, to, about, shall: completes a future cue
  kNegator,       ///< not, no, never, stop, without, instead
  kScopeBreak,    ///< but, and, just, so: ends a negation's scope
  kDestination,   ///< "to": "over to the office" is a destination, not an obstacle
  kDeterminer,    ///< the, a, this, my: what follows is a noun
  kCount
};

inline constexpr std::size_t kConceptCount = static_cast<std::size_t>(Concept::kCount);

/// A set of concepts (a word can belong to several, e.g. "upstairs" is both
/// upward and stairs).
class ConceptSet {
 public:
  constexpr ConceptSet() = default;
  ConceptSet(std::initializer_list<Concept> cs) {
    for (Concept c : cs) Add(c);
  }
  void Add(Concept c) { bits_.set(static_cast<std::size_t>(c)); }
  void Add(const ConceptSet& o) { bits_ |= o.bits_; }
  void Remove(Concept c) { bits_.reset(static_cast<std::size_t>(c)); }
  /// True when the two sets share a concept.
  [[nodiscard]] bool Intersects(const ConceptSet& o) const { return (bits_ & o.bits_).any(); }
  [[nodiscard]] bool Has(Concept c) const { return bits_.test(static_cast<std::size_t>(c)); }
  [[nodiscard]] bool Empty() const { return bits_.none(); }
  bool operator==(const ConceptSet&) const = default;

 private:
  std::bitset<kConceptCount> bits_;
};

/// The name a site uses for a concept in its extra phrases ("climb",
/// "vertical_ladder", ...); every concept has one.
std::string_view ConceptName(Concept c);
/// Inverse of ConceptName; nullopt for an unknown name.
std::optional<Concept> ConceptFromName(std::string_view name);

}  // namespace locomem::agent::local
