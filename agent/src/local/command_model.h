// Internal: command understanding from general language knowledge.
//
// The command is tokenised (lower case, contractions expanded), cues are
// read from word classes (verbs of walking, climbing, stepping over, bending,
// sitting, standing; directions; objects; tense; negation; "again"/"back")
// and combined by rules into a distribution over the 12 modes. No sentence
// is memorised: the classes hold general synonyms.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mode_dist.h"

namespace locomem::agent::local {

struct CommandEvidence {
  ModeDist probabilities{};
  /// In [0,1]: how little the command pins down one mode.
  double vagueness = 1.0;
  /// Words that decided, with their meaning, e.g. "'down' (downward)".
  std::vector<std::string> cues;
  /// One sentence on the intent read from the command.
  std::string intent;
  bool future_tense = false;  ///< "I'll", "going to", "wanna": an intent.
  bool repeated = false;      ///< "again", "back": a repeat of earlier activity.
  bool negated = false;       ///< a negated verb was ignored.
  bool direction_up = false;
  bool direction_down = false;
  /// True when the command names something the frames should show
  /// (ladder, stairs, pipe, box, overhead, seat).
  bool names_object = false;
};

/// Pure function of the text; deterministic.
CommandEvidence UnderstandCommand(std::string_view command);

}  // namespace locomem::agent::local
