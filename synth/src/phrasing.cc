// Varied clear and vague phrasings per mode, and wrong safety-critical ones.
#include "phrasing.h"

#include <array>
#include <span>
#include <string_view>
#include <vector>

namespace locomem::synth::internal {
namespace {

using List = std::vector<std::string_view>;

struct Phrases {
  List clear;
  List vague;
};

const Phrases& PhrasesFor(Mode mode) {
  static const std::array<Phrases, kModeCount> kPhrases = {{
      // Construction Ladder Down Climbing
      {{"I'm climbing down the step ladder.", "Going down the A-frame ladder now.",
        "Climbing down this construction ladder."},
       {"Heading down.", "Getting off this thing.", "Coming down now."}},
      // Construction Ladder Up Climbing
      {{"I'm climbing up the step ladder.", "Going up the A-frame ladder.",
        "Climbing this construction ladder."},
       {"Going up here.", "Let me get up there.", "Up I go."}},
      // Vertical Ladder Down Climbing
      {{"I'm climbing down the vertical ladder.", "Going down the fixed ladder.",
        "Climbing down the wall ladder now."},
       {"Going down.", "Time to head back down.", "I'm heading down."}},
      // Vertical Ladder Up Climbing
      {{"I'm climbing up the vertical ladder.", "Going up the fixed ladder.",
        "I want to climb this wall ladder."},
       {"Heading up.", "Going up there.", "Let's get up top."}},
      // Level-Ground Navigation
      {{"I'm walking.", "Walking forward.", "I'm walking to the next area.", "Walking straight ahead."},
       {"Moving on.", "Let's go.", "Over there.", "Continuing."}},
      // Low Space Navigation
      {{"I'm ducking under the beam.", "Crouching through the low space.", "Going under this low ceiling."},
       {"Going through here.", "Squeezing past.", "Watch my head."}},
      // Sitting Down
      {{"I'm sitting down.", "Sitting on the bench.", "Taking a seat."},
       {"Taking a break.", "Resting a bit.", "Let me rest here."}},
      // Standing Up
      {{"I'm standing up.", "Getting up from the bench.", "Standing back up."},
       {"Back to work.", "Okay, let's go.", "Break's over."}},
      // Stair Ascension
      {{"I'm going up the stairs.", "Climbing the stairs.", "Walking up the staircase."},
       {"Going up.", "Heading upstairs.", "Up we go."}},
      // Stair Descension
      {{"I'm going down the stairs.", "Walking down the staircase.", "Descending the stairs."},
       {"Going down.", "Heading downstairs.", "Down we go."}},
      // Stepping over Box
      {{"I'm stepping over the box.", "Stepping over this crate.", "Going over the box."},
       {"Getting past this.", "Over this thing.", "Careful here."}},
      // Stepping over Pipe
      {{"I'm stepping over the pipe.", "Stepping across this pipe.", "Going over the pipe."},
       {"Getting over this.", "Mind the floor.", "Careful, stepping."}},
  }};
  return kPhrases[static_cast<std::size_t>(ModeIndex(mode))];
}

// Wrong commands that would be dangerous if trusted: they name level walking
// (or the opposite direction) when the frames show a descent or an obstacle.
const List& WrongFor(Mode mode) {
  static const List kWalk = {"I'm walking forward.", "Just walking straight.", "Walking ahead."};
  static const List kDescent = {"I'm walking forward.", "Just walking straight.", "I'm going up.",
                                "Climbing up now."};
  switch (mode) {
    case Mode::kConstructionLadderDown:
    case Mode::kVerticalLadderDown:
    case Mode::kStairDescension:
      return kDescent;
    default:
      return kWalk;
  }
}

std::string_view Pick(const List& list, std::mt19937_64& rng) {
  return list[std::uniform_int_distribution<std::size_t>(0, list.size() - 1)(rng)];
}

}  // namespace

bool CanBeSafetyCritical(Mode mode) {
  switch (mode) {
    case Mode::kConstructionLadderDown:
    case Mode::kVerticalLadderDown:
    case Mode::kStairDescension:
    case Mode::kLowSpace:
    case Mode::kSteppingOverBox:
    case Mode::kSteppingOverPipe:
      return true;
    default:
      return false;
  }
}

std::string PickCommand(Mode mode, CommandType type, std::mt19937_64& rng) {
  switch (type) {
    case CommandType::kClear:
      return std::string(Pick(PhrasesFor(mode).clear, rng));
    case CommandType::kVague:
      return std::string(Pick(PhrasesFor(mode).vague, rng));
    case CommandType::kSafetyCritical:
      return std::string(Pick(WrongFor(mode), rng));
  }
  return {};
}

}  // namespace locomem::synth::internal
