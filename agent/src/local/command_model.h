// Internal: command understanding from general language knowledge.
//
// The command is tokenised (lower case, contractions expanded,
// command_text.h), its words are mapped to concept classes (verbs of
// walking, climbing, stepping over, bending, sitting, standing; directions;
// objects; tense; negation; "again"/"back") by the command lexicon — WordNet
// for content words, a phrase table for construction idioms
// (command_lexicon.h) — and rules combine the classes into a distribution
// over the 12 modes. No sentence is memorised.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "command_lexicon.h"
#include "locomem/agent/local/local_backend_config.h"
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

/// Reads commands. Owns its lexicon (and so the WordNet word cache); one
/// instance serves any number of threads. Deterministic: the same text
/// always gives the same evidence.
class CommandModel {
 public:
  CommandModel();
  explicit CommandModel(CommandLexicon::Options options);
  /// `rules` switches reading rules off (ablation); the default has them all on.
  CommandModel(CommandLexicon::Options options, const LocalRules& rules);

  [[nodiscard]] CommandEvidence Understand(std::string_view command) const;

  [[nodiscard]] const CommandLexicon& lexicon() const { return lexicon_; }

 private:
  CommandLexicon lexicon_;
  LocalRules rules_;
};

}  // namespace locomem::agent::local
