// Command understanding on phrasings that are not in the dataset: the
// lexicon must generalise (synonyms, contractions, negation, tense).
#include <gtest/gtest.h>

#include "command_model.h"

namespace locomem::agent::local {
namespace {

/// One model for the whole test program: its WordNet cache is shared by the
/// tests, as one backend's is by its events.
const CommandModel& Model() {
  static const CommandModel model;
  return model;
}
CommandEvidence UnderstandCommand(std::string_view text) {
  return Model().Understand(text);
}

Mode Top(const CommandEvidence& e) {
  return ModeAt(ArgMax(e.probabilities));
}
double P(const CommandEvidence& e, Mode m) {
  return e.probabilities[static_cast<std::size_t>(ModeIndex(m))];
}

struct Case {
  const char* text;
  Mode expected;
};

TEST(CommandUnderstanding, WalkingLeavesRoomForSteppingOverButNotForClimbing) {
  // Stepping over what lies on the floor is still "walking" to a worker;
  // climbing or sitting is not.
  for (const char* text : {"Strolling along the corridor", "I'll walk on ahead"}) {
    const CommandEvidence e = UnderstandCommand(text);
    EXPECT_EQ(Top(e), Mode::kLevelGround) << text;
    EXPECT_GT(P(e, Mode::kSteppingOverBox), 2.0 * P(e, Mode::kConstructionLadderUp)) << text;
    EXPECT_GT(P(e, Mode::kSteppingOverPipe), 2.0 * P(e, Mode::kSittingDown)) << text;
  }
}

TEST(CommandUnderstanding, UnseenPhrasingsMapToTheRightMode) {
  const Case cases[] = {
      {"Ascending the staircase now", Mode::kStairAscension},
      {"Walking up the steps", Mode::kStairAscension},
      {"Heading downstairs", Mode::kStairDescension},
      {"I'll descend the fixed ladder", Mode::kVerticalLadderDown},
      {"Going up the caged ladder", Mode::kVerticalLadderUp},
      {"Let me get on the stepladder", Mode::kConstructionLadderUp},
      {"Scaling the A-frame", Mode::kConstructionLadderUp},
      {"Coming down the a shaped ladder", Mode::kConstructionLadderDown},
      {"Gonna crouch under this beam", Mode::kLowSpace},
      {"Ducking under the low duct", Mode::kLowSpace},
      {"Going under this low ceiling", Mode::kLowSpace},
      {"Walking underneath the scaffold beams", Mode::kLowSpace},
      {"Hopping over the hose", Mode::kSteppingOverPipe},
      {"Step across these crates", Mode::kSteppingOverBox},
      {"I'll sit on this bench for a moment", Mode::kSittingDown},
      {"Getting up from the chair", Mode::kStandingUp},
      {"Strolling along the corridor", Mode::kLevelGround},
      {"Proceeding ahead on the platform", Mode::kLevelGround},
  };
  for (const Case& c : cases) {
    const CommandEvidence e = UnderstandCommand(c.text);
    EXPECT_EQ(Top(e), c.expected) << "\"" << c.text << "\" -> " << DescribeTop(e.probabilities);
  }
}

TEST(CommandUnderstanding, HeadingUpSpreadsOverStairsAndBothLadders) {
  const CommandEvidence e = UnderstandCommand("I'm heading up");
  EXPECT_LT(P(e, Mode::kStairAscension), 0.6);
  EXPECT_GT(P(e, Mode::kStairAscension), 0.15);
  EXPECT_GT(P(e, Mode::kConstructionLadderUp), 0.08);
  EXPECT_GT(P(e, Mode::kVerticalLadderUp), 0.08);
  EXPECT_LT(P(e, Mode::kConstructionLadderDown), 0.05);
  EXPECT_GT(e.vagueness, 0.5);
}

TEST(CommandUnderstanding, ASpecificLadderCommandIsPeakedAndClear) {
  const CommandEvidence e = UnderstandCommand("I'm climbing down this vertical ladder");
  EXPECT_EQ(Top(e), Mode::kVerticalLadderDown);
  EXPECT_GT(P(e, Mode::kVerticalLadderDown), 0.7);
  EXPECT_LT(P(e, Mode::kConstructionLadderDown), 0.1);
  EXPECT_LT(e.vagueness, 0.35);
  EXPECT_TRUE(e.direction_down);
  EXPECT_TRUE(e.names_object);
}

TEST(CommandUnderstanding, GenericVerbsAreVaguerThanSpecificOnes) {
  EXPECT_GT(UnderstandCommand("I'm moving").vagueness, UnderstandCommand("I'm walking").vagueness);
  EXPECT_GT(UnderstandCommand("I'm hopping over something").vagueness,
            UnderstandCommand("I'm hopping over the pipes").vagueness);
  EXPECT_GT(UnderstandCommand("Okay, here we are").vagueness, 0.6);
}

TEST(CommandUnderstanding, NegatedVerbIsDiscounted) {
  const CommandEvidence e = UnderstandCommand("I'm not climbing, just walking");
  EXPECT_EQ(Top(e), Mode::kLevelGround);
  EXPECT_TRUE(e.negated);
  EXPECT_LT(P(e, Mode::kConstructionLadderUp) + P(e, Mode::kVerticalLadderUp), 0.15);
}

TEST(CommandUnderstanding, TenseAndRepetitionAreRecognised) {
  EXPECT_TRUE(UnderstandCommand("I'm gonna climb that ladder").future_tense);
  EXPECT_TRUE(UnderstandCommand("I will step over the box").future_tense);
  EXPECT_FALSE(UnderstandCommand("I'm stepping over the box").future_tense);
  EXPECT_TRUE(UnderstandCommand("Crouching again").repeated);
  EXPECT_TRUE(UnderstandCommand("walking back").repeated);
}

TEST(CommandUnderstanding, CuesNameTheDecidingWords) {
  const CommandEvidence e = UnderstandCommand("Descending the stairway");
  bool saw_stairs = false, saw_descend = false;
  for (const auto& c : e.cues) {
    saw_stairs |= c.find("'stairway'") != std::string::npos;
    saw_descend |= c.find("'descending'") != std::string::npos;
  }
  EXPECT_TRUE(saw_stairs);
  EXPECT_TRUE(saw_descend);
}

TEST(CommandUnderstanding, ProbabilitiesAreADistributionForAnyInput) {
  for (const char* text :
       {"", "   ", "\xE2\x80\x99\xE2\x80\x99", "ladder ladder ladder up down", "1234 !!!"}) {
    const CommandEvidence e = UnderstandCommand(text);
    double sum = 0.0;
    for (double p : e.probabilities) {
      EXPECT_GE(p, 0.0);
      sum += p;
    }
    EXPECT_NEAR(sum, 1.0, 1e-9) << text;
    EXPECT_GE(e.vagueness, 0.0);
    EXPECT_LE(e.vagueness, 1.0);
  }
}

}  // namespace
}  // namespace locomem::agent::local
