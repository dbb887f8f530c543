// The WordNet synsets that seed each concept class.
//
// A seed is named by lemma and WordNet 3.0 sense number (check one with
// `wn LEMMA -over`). A word belongs to a seed's classes when one of its
// senses is the seed's synset or lies at most `max_depth` hypernym steps
// below it; the search stops at the first seed it meets, so the more
// specific seed wins ("stepladder" is a kind of "ladder", which WordNet files
// under "stairs": each is seeded, and each word takes its nearest seed).
// Deep seeds (travel, walk, box) gather many words; shallow ones (ascend,
// descend, platform) only their synonyms, where their hyponyms would mislead
// ("fall" and "dive" are kinds of "descend", a "pallet" is a kind of
// "platform").
//
// The seed lemmas double as the vocabulary when the WordNet database is
// missing, so each seed is named by its most common lemma.
#include "wordnet_seeds.h"

namespace locomem::agent::local {
namespace {

using C = Concept;
constexpr WordClass V = WordClass::kVerb;
constexpr WordClass N = WordClass::kNoun;

const ConceptSeed kSeeds[] = {
    // ---- Verbs of locomotion ----
    {"climb", V, 1, {C::kClimb}, 2},      // go upward with gradual progress: clamber, scramble, shin
    {"climb", V, 2, {C::kClimb}, 1},      // move with difficulty, by grasping
    {"ascend", V, 1, {C::kAscend}, 0},    // travel up
    {"descend", V, 1, {C::kDescend}, 0},  // move downward (its hyponyms fall, dive, sink: not climbing)
    {"walk", V, 1, {C::kWalk}, 2},        // stroll, march, pace, trudge, amble, stride, hike
    {"run", V, 1, {C::kWalk}, 1},         // move fast on foot
    {"jog", V, 3, {C::kWalk}, 1},         // run for exercise
    {"travel", V, 1, {C::kMove}, 3},      // go, move, head, come, proceed, advance, pass
    {"step", V, 1, {C::kStep}, 1},        // shift or move by taking a step
    {"step", V, 2, {C::kStep}, 1},        // put down the foot, tread
    {"cross", V, 1, {C::kStep}, 1},       // traverse, pass over, get over, get across
    {"jump", V, 1, {C::kLeap}, 3},        // leap, bound, hop, skip, vault, hurdle
    {"straddle", V, 1, {C::kLeap}, 0},    // stand astride of
    // ---- Verbs of posture ----
    {"bend", V, 4, {C::kBend}, 1},   // crouch, stoop, bow
    {"squat", V, 1, {C::kBend}, 1},  // crouch, hunker (WordNet files it under "sit")
    {"duck", V, 1, {C::kBend}, 1},   // move the head or body quickly down
    {"crawl", V, 1, {C::kBend}, 1},  // creep: the body near the ground
    {"kneel", V, 1, {C::kBend}, 0},
    {"hunch", V, 1, {C::kBend}, 0},        // hunch over
    {"sit", V, 1, {C::kSit}, 1},           // be seated; perch
    {"sit", V, 3, {C::kSit}, 1},           // take a seat
    {"stand", V, 1, {C::kStand}, 0},       // be upright
    {"rise", V, 3, {C::kStand}, 1},        // rise to one's feet: get up, stand up, arise
    {"straighten", V, 1, {C::kStand}, 0},  // straighten up
    {"lower", V, 1, {C::kLower}, 0},       // move oneself to a lower position
    // ---- Things ----
    {"ladder", N, 1, {C::kLadder}, 2},
    {"stepladder", N, 1, {C::kLadder, C::kConstructionLadder}, 1},
    {"stairs", N, 1, {C::kStairs}, 1},    // stairs, steps
    {"stairway", N, 1, {C::kStairs}, 2},  // staircase, flight of stairs, fire escape
    {"stair", N, 1, {C::kStairs}, 0},     // one step (also found as part of a stairway)
    {"pipe", N, 2, {C::kPipe}, 1},        // piping
    {"tube", N, 1, {C::kPipe}, 2},        // tubing, hose, pipeline
    {"conduit", N, 1, {C::kPipe}, 1},     // duct, drain, culvert
    {"cable", N, 2, {C::kPipe}, 1},       // a conductor for power or signals
    {"cable", N, 3, {C::kPipe}, 1},       // a thick rope of hemp or steel wire
    {"wire", N, 2, {C::kPipe}, 1},
    {"cord", N, 3, {C::kPipe}, 0},      // electric cord
    {"rod", N, 1, {C::kPipe}, 1},       // pole, bar lying across the way
    {"box", N, 1, {C::kBox}, 2},        // crate, carton, chest, toolbox
    {"container", N, 1, {C::kBox}, 2},  // bin, bucket, drum, case
    {"ceiling", N, 1, {C::kOverhead}, 1},
    {"beam", N, 2, {C::kOverhead}, 2},  // girder, joist, rafter, crossbeam
    {"crawlspace", N, 1, {C::kOverhead}, 0},
    {"tunnel", N, 1, {C::kOverhead}, 1},
    {"headroom", N, 1, {C::kOverhead}, 0},  // clearance
    {"floor", N, 1, {C::kGround}, 1},       // flooring
    {"floor", N, 2, {C::kGround}, 0},       // a storey, a level
    {"ground", N, 1, {C::kGround}, 0},
    {"platform", N, 1, {C::kGround}, 0},
    {"walkway", N, 1, {C::kGround}, 1},
    {"corridor", N, 1, {C::kGround}, 1},
    {"hallway", N, 1, {C::kGround}, 1},
    {"catwalk", N, 2, {C::kGround}, 0},
    {"deck", N, 1, {C::kGround}, 1},
    {"aisle", N, 1, {C::kGround}, 0},
    {"passage", N, 3, {C::kGround}, 0},  // a way through
    {"passageway", N, 1, {C::kGround}, 1},
    {"room", N, 1, {C::kGround}, 1},
    {"yard", N, 2, {C::kGround}, 0},     // grounds around a building
    {"yard", N, 3, {C::kGround}, 1},     // land enclosed for an activity
    {"seat", N, 3, {C::kSeat}, 2},       // chair, bench, stool
    {"obstacle", N, 2, {C::kThing}, 1},  // an obstruction in the way
    {"obstruction", N, 1, {C::kThing}, 1},
};

}  // namespace

std::span<const ConceptSeed> ConceptSeeds() {
  return kSeeds;
}

}  // namespace locomem::agent::local
