// The safety guard's default table, replacements and configurable policy.
#include "locomem/agent/safety_guard.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace locomem::agent {
namespace {

std::vector<double> Probs(std::initializer_list<std::pair<Mode, double>> entries) {
  std::vector<double> p(12, 0.0);
  for (const auto& [m, v] : entries) p[static_cast<std::size_t>(ModeIndex(m))] = v;
  return p;
}

TEST(SafetyGuardTest, NoPreviousModeAllowsEverything) {
  SafetyGuard g;
  for (Mode m : kAllModes) {
    const GuardVerdict v = g.Check(std::nullopt, m);
    EXPECT_FALSE(v.overridden);
    EXPECT_EQ(v.final_mode, m);
  }
}

TEST(SafetyGuardTest, WalkingForwardAtTheTopOfAConstructionLadderBecomesTheDescent) {
  // The paper's safety-critical example.
  SafetyGuard g;
  const GuardVerdict v = g.Check(Mode::kConstructionLadderUp, Mode::kLevelGround);
  EXPECT_TRUE(v.overridden);
  EXPECT_EQ(v.original_mode, Mode::kLevelGround);
  EXPECT_EQ(v.final_mode, Mode::kConstructionLadderDown);
  ASSERT_TRUE(v.previous_mode.has_value());
  EXPECT_EQ(*v.previous_mode, Mode::kConstructionLadderUp);
  EXPECT_NE(v.reason.find("Level-Ground Navigation is not allowed after Construction Ladder Up Climbing"),
            std::string::npos)
      << v.reason;
  EXPECT_NE(v.reason.find("replaced by Construction Ladder Down Climbing"), std::string::npos);
}

TEST(SafetyGuardTest, DefaultTableKeepsTheNaturalTransitions) {
  SafetyGuard g;
  // Transitions that a real recording contains must never be overridden.
  const std::vector<std::pair<Mode, Mode>> natural = {
      {Mode::kLevelGround, Mode::kConstructionLadderUp},
      {Mode::kConstructionLadderUp, Mode::kConstructionLadderDown},
      {Mode::kConstructionLadderDown, Mode::kLevelGround},
      {Mode::kLevelGround, Mode::kVerticalLadderUp},
      {Mode::kVerticalLadderUp, Mode::kVerticalLadderDown},
      {Mode::kVerticalLadderUp, Mode::kLevelGround},
      {Mode::kLevelGround, Mode::kVerticalLadderDown},
      {Mode::kVerticalLadderDown, Mode::kLevelGround},
      {Mode::kLevelGround, Mode::kSittingDown},
      {Mode::kSittingDown, Mode::kStandingUp},
      {Mode::kStandingUp, Mode::kLevelGround},
      {Mode::kLevelGround, Mode::kLowSpace},
      {Mode::kLowSpace, Mode::kSittingDown},
      {Mode::kSteppingOverBox, Mode::kLowSpace},
      {Mode::kLevelGround, Mode::kStairAscension},
      {Mode::kStairDescension, Mode::kLevelGround},
      {Mode::kLevelGround, Mode::kSteppingOverPipe},
      {Mode::kLevelGround, Mode::kLevelGround},
  };
  for (const auto& [from, to] : natural) {
    EXPECT_TRUE(g.Allowed(from, to)) << ModeName(from) << " -> " << ModeName(to);
  }
}

TEST(SafetyGuardTest, NeverSittingOrStairsDirectlyFromALadder) {
  SafetyGuard g;
  for (Mode ladder : {Mode::kConstructionLadderUp, Mode::kConstructionLadderDown, Mode::kVerticalLadderUp,
                      Mode::kVerticalLadderDown}) {
    for (Mode bad : {Mode::kSittingDown, Mode::kStairAscension, Mode::kStairDescension, Mode::kStandingUp}) {
      EXPECT_FALSE(g.Allowed(ladder, bad)) << ModeName(ladder) << " -> " << ModeName(bad);
      const GuardVerdict v = g.Check(ladder, bad);
      EXPECT_TRUE(v.overridden);
      EXPECT_TRUE(g.Allowed(ladder, v.final_mode));
    }
  }
}

TEST(SafetyGuardTest, StandingUpOnlyAfterSittingDown) {
  SafetyGuard g;
  for (Mode from : kAllModes) {
    EXPECT_EQ(g.Allowed(from, Mode::kStandingUp), from == Mode::kSittingDown) << ModeName(from);
  }
  const GuardVerdict v = g.Check(Mode::kSittingDown, Mode::kLevelGround);
  EXPECT_TRUE(v.overridden);
  EXPECT_EQ(v.final_mode, Mode::kStandingUp);
  EXPECT_EQ(g.Check(Mode::kLevelGround, Mode::kStandingUp).final_mode, Mode::kLevelGround);
}

TEST(SafetyGuardTest, ProbabilitiesRankTheAllowedReplacements) {
  SafetyGuard g;
  // From a vertical ladder ascent, a Stair Ascension answer whose second
  // choice is to keep climbing: the most probable allowed mode wins.
  const auto p =
      Probs({{Mode::kStairAscension, 0.6}, {Mode::kVerticalLadderUp, 0.3}, {Mode::kVerticalLadderDown, 0.1}});
  const GuardVerdict v = g.Check(Mode::kVerticalLadderUp, Mode::kStairAscension, p);
  EXPECT_TRUE(v.overridden);
  EXPECT_EQ(v.final_mode, Mode::kVerticalLadderUp);
  EXPECT_NE(v.reason.find("most probable allowed mode (p=0.3)"), std::string::npos) << v.reason;
  // Without probabilities the preferred continuation (the descent) is chosen.
  EXPECT_EQ(g.Check(Mode::kVerticalLadderUp, Mode::kStairAscension).final_mode, Mode::kVerticalLadderDown);
}

/// A proposal with scores and (optionally) a distribution.
Perception Proposal(Mode mode, double confidence, double vagueness, double discrepancy,
                    std::vector<double> probabilities = {}) {
  Perception p;
  p.mode = mode;
  p.scores = {confidence, vagueness, discrepancy, 0.5};
  p.mode_probabilities = std::move(probabilities);
  return p;
}

TEST(SafetyGuardTest, AClearConfidentCommandIsKeptAgainstAnUncertainPreviousMode) {
  SafetyGuard g;
  // A ladder ascent answered with confidence 0.12, then a clear "I'm standing up".
  const PreviousMode uncertain{Mode::kConstructionLadderUp, 0.12, 10.0};
  const Perception clear = Proposal(Mode::kStandingUp, 0.95, 0.2, 0.3);
  const GuardVerdict kept = g.Check(uncertain, clear);
  EXPECT_FALSE(kept.overridden);
  EXPECT_TRUE(kept.kept);
  EXPECT_FALSE(kept.needs_confirmation);
  EXPECT_EQ(kept.final_mode, Mode::kStandingUp);
  EXPECT_NE(kept.reason.find("kept: the previous mode was uncertain (confidence 0.12 < 0.5)"),
            std::string::npos)
      << kept.reason;

  // The same command after a confident ascent is still judged.
  const GuardVerdict certain = g.Check(PreviousMode{Mode::kConstructionLadderUp, 0.9, 10.0}, clear);
  EXPECT_TRUE(certain.overridden);
  EXPECT_FALSE(certain.kept);
  EXPECT_TRUE(g.Allowed(Mode::kConstructionLadderUp, certain.final_mode));
  // So is a vague, a contradicted or an unsure command after the uncertain one.
  for (const Perception& unclear :
       {Proposal(Mode::kStandingUp, 0.95, 0.6, 0.3), Proposal(Mode::kStandingUp, 0.95, 0.2, 0.7),
        Proposal(Mode::kStandingUp, 0.6, 0.2, 0.3)}) {
    const GuardVerdict v = g.Check(uncertain, unclear);
    EXPECT_TRUE(v.overridden);
    EXPECT_FALSE(v.kept);
  }
  // The paper's case ("I'm walking forward" at the top of the ladder) is
  // contradicted by the frames, so it is replaced even after an uncertain ascent.
  EXPECT_EQ(g.Check(uncertain, Proposal(Mode::kLevelGround, 0.9, 0.28, 0.69)).final_mode,
            Mode::kConstructionLadderDown);
}

TEST(SafetyGuardTest, AnImprobableReplacementGivesTheConservativeModeAndAsksForConfirmation) {
  SafetyGuard g;
  // From a vertical ladder ascent Stair Ascension is forbidden; the allowed
  // modes (VUp, VDwn, LGN) are all improbable: level ground, confirm.
  const auto p = Probs({{Mode::kStairAscension, 0.88},
                        {Mode::kVerticalLadderUp, 0.06},
                        {Mode::kVerticalLadderDown, 0.04},
                        {Mode::kLevelGround, 0.02}});
  const GuardVerdict v = g.Check(PreviousMode{Mode::kVerticalLadderUp, 0.9, 0.0},
                                 Proposal(Mode::kStairAscension, 0.88, 0.6, 0.5, p));
  EXPECT_TRUE(v.overridden);
  EXPECT_TRUE(v.needs_confirmation);
  EXPECT_EQ(v.final_mode, Mode::kLevelGround);
  EXPECT_NE(
      v.reason.find("the most probable allowed mode, Vertical Ladder Up Climbing, is improbable (p=0.06 < "
                    "0.15), so the conservative mode (p=0.02); needs confirmation"),
      std::string::npos)
      << v.reason;

  // Level ground is forbidden after a construction ladder ascent: the safest
  // allowed mode of the table (the descent), not the 0.06 "keep climbing".
  const auto su = Probs({{Mode::kStandingUp, 0.93}, {Mode::kConstructionLadderUp, 0.06}});
  const GuardVerdict c = g.Check(PreviousMode{Mode::kConstructionLadderUp, 0.9, 0.0},
                                 Proposal(Mode::kStandingUp, 0.93, 0.6, 0.5, su));
  EXPECT_TRUE(c.needs_confirmation);
  EXPECT_EQ(c.final_mode, Mode::kConstructionLadderDown);
  // And after sitting down: standing up.
  const GuardVerdict sd =
      g.Check(PreviousMode{Mode::kSittingDown, 0.9, 0.0},
              Proposal(Mode::kStairAscension, 0.9, 0.6, 0.5, Probs({{Mode::kStairAscension, 1.0}})));
  EXPECT_TRUE(sd.needs_confirmation);
  EXPECT_EQ(sd.final_mode, Mode::kStandingUp);

  // A probable replacement is no question.
  const auto probable = Probs({{Mode::kStairAscension, 0.6}, {Mode::kVerticalLadderUp, 0.3}});
  const GuardVerdict r = g.Check(PreviousMode{Mode::kVerticalLadderUp, 0.9, 0.0},
                                 Proposal(Mode::kStairAscension, 0.6, 0.6, 0.5, probable));
  EXPECT_FALSE(r.needs_confirmation);
  EXPECT_EQ(r.final_mode, Mode::kVerticalLadderUp);
}

TEST(SafetyGuardTest, ThresholdsAreConfigurableAndValidated) {
  GuardThresholds t;
  EXPECT_TRUE(ValidateGuardThresholds(t).ok());
  t.replacement_floor = 0.0;  // no floor: the most probable allowed mode, however improbable
  SafetyGuard no_floor(DefaultGuardPolicy(), t);
  const auto p = Probs({{Mode::kStairAscension, 0.88}, {Mode::kVerticalLadderUp, 0.06}});
  const GuardVerdict v = no_floor.Check(PreviousMode{Mode::kVerticalLadderUp, 0.9, 0.0},
                                        Proposal(Mode::kStairAscension, 0.88, 0.6, 0.5, p));
  EXPECT_FALSE(v.needs_confirmation);
  EXPECT_EQ(v.final_mode, Mode::kVerticalLadderUp);

  GuardThresholds bad;
  bad.clear_min_confidence = 1.5;
  EXPECT_NE(ValidateGuardThresholds(bad).message().find("clear_min_confidence must be in [0, 1]"),
            std::string::npos);
  bad = {};
  bad.replacement_floor = 0.6;  // above uncertain_previous_below (0.5)
  EXPECT_NE(ValidateGuardThresholds(bad).message().find("must not exceed uncertain_previous_below"),
            std::string::npos);
}

TEST(SafetyGuardTest, ABareTableFallsBackToTheSafetyOrder) {
  TransitionTable t{};
  for (auto& row : t) row.fill(true);
  t[ModeIndex(Mode::kLowSpace)][ModeIndex(Mode::kSittingDown)] = false;
  SafetyGuard g(t);
  const GuardVerdict v = g.Check(Mode::kLowSpace, Mode::kSittingDown);
  EXPECT_TRUE(v.overridden);
  EXPECT_EQ(v.final_mode, SafetyOrder()[0]);
  EXPECT_FALSE(g.Check(Mode::kLowSpace, Mode::kStandingUp).overridden);
}

TEST(SafetyGuardTest, LoadsAPolicyFromYamlAndJson) {
  auto p = ParseGuardPolicy(R"(
base: permissive
transitions:
  CUp:
    allowed: [CUp, "Construction Ladder Down Climbing"]
    prefer: [CDwn]
    reason: "stay on the ladder"
)");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  SafetyGuard g(*p);
  EXPECT_TRUE(g.Allowed(Mode::kLevelGround, Mode::kStandingUp));  // permissive base
  const GuardVerdict v = g.Check(Mode::kConstructionLadderUp, Mode::kLevelGround);
  EXPECT_EQ(v.final_mode, Mode::kConstructionLadderDown);
  EXPECT_NE(v.reason.find("stay on the ladder"), std::string::npos);

  auto j = ParseGuardPolicy(R"({"transitions": {"SD": {"allowed": ["SD", "SU", "LGN"]}}})");
  ASSERT_TRUE(j.ok()) << j.status().ToString();
  EXPECT_TRUE(SafetyGuard(*j).Allowed(Mode::kSittingDown, Mode::kLevelGround));
  EXPECT_FALSE(SafetyGuard(*j).Allowed(Mode::kConstructionLadderUp, Mode::kLevelGround));  // default base
}

TEST(SafetyGuardTest, RejectsBadPolicies) {
  EXPECT_NE(ParseGuardPolicy("transitions: {Flying: {allowed: []}}")
                .status()
                .message()
                .find("'Flying' is not a mode"),
            std::string::npos);
  // Unknown keys in the one format of every config file, with the key's path.
  EXPECT_EQ(ParseGuardPolicy("transition: {}")
                .status()
                .message()
                .rfind("config: unknown key 'transition' (known: transitions, base)", 0),
            0u);
  EXPECT_EQ(ParseGuardPolicy("transitions: {CUp: {allow: [CUp]}}")
                .status()
                .message()
                .rfind("config: unknown key 'transitions.CUp.allow' (known: allowed, prefer, reason)", 0),
            0u);
  EXPECT_NE(ParseGuardPolicy("transitions: {CUp: {allowed: [CUp], prefer: [LGN]}}")
                .status()
                .message()
                .find("is not in 'allowed'"),
            std::string::npos);
  EXPECT_FALSE(ParseGuardPolicy("{{{").ok());
  EXPECT_EQ(LoadGuardPolicyFile("/nonexistent/guard.yaml").status().code(), StatusCode::kNotFound);
}

TEST(SafetyGuardTest, LoadsAPolicyFile) {
  const auto path =
      std::filesystem::temp_directory_path() / ("locomem_guard_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(path);
    out << "transitions:\n  LGN:\n    allowed: [LGN]\n";
  }
  auto p = LoadGuardPolicyFile(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_FALSE(SafetyGuard(*p).Allowed(Mode::kLevelGround, Mode::kLowSpace));
}

}  // namespace
}  // namespace locomem::agent
