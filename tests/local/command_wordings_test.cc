// Command language from a lexical resource: everyday wordings of clear
// commands, none of them said in the development recording (checked with
// tools/local-dev/check_unseen_wordings.py), read through WordNet and the
// construction phrase table.
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "command_model.h"
#include "locomem/agent/agent_config.h"
#include "locomem/agent/local/local_backend.h"

namespace locomem::agent::local {
namespace {

const CommandModel& Model() {
  static const CommandModel model;
  return model;
}

Mode Top(const CommandEvidence& e) {
  return ModeAt(ArgMax(e.probabilities));
}

struct Wording {
  const char* text;
  Mode expected;
};

// Clear commands in everyday language, four or more per mode.
const Wording kWordings[] = {
    {"Time to clamber up the stepladder", Mode::kConstructionLadderUp},
    {"Going up the A-frame to reach the light fitting", Mode::kConstructionLadderUp},
    {"Scrambling up the folding ladder", Mode::kConstructionLadderUp},
    {"Heading up the step ladder now", Mode::kConstructionLadderUp},
    {"Up the trestle ladder I go", Mode::kConstructionLadderUp},
    {"I'm getting up on the stepladder", Mode::kConstructionLadderUp},
    {"Coming back down off the stepladder", Mode::kConstructionLadderDown},
    {"Getting down off the step ladder", Mode::kConstructionLadderDown},
    {"Descending the A-frame carefully", Mode::kConstructionLadderDown},
    {"Making my way down the stepladder", Mode::kConstructionLadderDown},
    {"Easing down the folding ladder", Mode::kConstructionLadderDown},
    {"Right, coming off the stepladder now", Mode::kConstructionLadderDown},
    {"Time to clamber up the rungs", Mode::kVerticalLadderUp},
    {"Going up the cat ladder onto the roof", Mode::kVerticalLadderUp},
    {"Climbing the fixed ladder up to the tank", Mode::kVerticalLadderUp},
    {"Shinning up the vertical ladder", Mode::kVerticalLadderUp},
    {"Scaling the caged ladder to the hatch", Mode::kVerticalLadderUp},
    {"Going back down the cat ladder", Mode::kVerticalLadderDown},
    {"Descending the fixed rungs", Mode::kVerticalLadderDown},
    {"Down the caged ladder I go", Mode::kVerticalLadderDown},
    {"Heading down the wall ladder", Mode::kVerticalLadderDown},
    {"Clambering down the fixed ladder into the pit", Mode::kVerticalLadderDown},
    {"Lowering myself down the vertical ladder", Mode::kVerticalLadderDown},
    {"Walking over to the site office", Mode::kLevelGround},
    {"Just strolling along the walkway", Mode::kLevelGround},
    {"Wandering over to the van", Mode::kLevelGround},
    {"Heading down the corridor to the lift", Mode::kLevelGround},
    {"Pacing the floor while I wait", Mode::kLevelGround},
    {"Trudging through the yard", Mode::kLevelGround},
    {"Ambling along the catwalk", Mode::kLevelGround},
    {"Moving across the yard to the cabin", Mode::kLevelGround},
    {"Ducking beneath this duct", Mode::kLowSpace},
    {"Crawling through the crawl space", Mode::kLowSpace},
    {"Stooping to get under the girder", Mode::kLowSpace},
    {"Hunkering down under the conveyor", Mode::kLowSpace},
    {"Squeezing through the low opening", Mode::kLowSpace},
    {"Mind my head, crouching under the pipework", Mode::kLowSpace},
    {"Taking a seat on the bench", Mode::kSittingDown},
    {"Sitting myself down on the crate", Mode::kSittingDown},
    {"Perching on the stool for a bit", Mode::kSittingDown},
    {"Having a seat on the bucket", Mode::kSittingDown},
    {"Grabbing a chair for a minute", Mode::kSittingDown},
    {"Getting back on my feet", Mode::kStandingUp},
    {"Rising from the bench", Mode::kStandingUp},
    {"Standing back up now", Mode::kStandingUp},
    {"Straightening up after the inspection", Mode::kStandingUp},
    {"Getting up off the stool", Mode::kStandingUp},
    {"Hauling myself up off the bench", Mode::kStandingUp},
    {"Taking the stairs up to level two", Mode::kStairAscension},
    {"Walking up the flight to the landing", Mode::kStairAscension},
    {"Heading upstairs now", Mode::kStairAscension},
    {"Going up the staircase", Mode::kStairAscension},
    {"Climbing the stairway to the next floor", Mode::kStairAscension},
    {"Going up the fire escape", Mode::kStairAscension},
    {"Heading downstairs now", Mode::kStairDescension},
    {"Walking down the steps to the basement", Mode::kStairDescension},
    {"Taking the stairs down", Mode::kStairDescension},
    {"Descending the staircase", Mode::kStairDescension},
    {"Going down the flight of stairs", Mode::kStairDescension},
    {"Stepping across the crate", Mode::kSteppingOverBox},
    {"Hopping over the carton", Mode::kSteppingOverBox},
    {"Climbing over the box", Mode::kSteppingOverBox},
    {"Jumping over the toolbox", Mode::kSteppingOverBox},
    {"Stepping over a pallet", Mode::kSteppingOverBox},
    {"Straddling the cardboard box", Mode::kSteppingOverBox},
    {"Hopping across the hose", Mode::kSteppingOverPipe},
    {"Stepping over the cables", Mode::kSteppingOverPipe},
    {"Striding over the conduit", Mode::kSteppingOverPipe},
    {"Leaping over the pipework", Mode::kSteppingOverPipe},
    {"Stepping past the tubing", Mode::kSteppingOverPipe},
    {"Stepping over the hoses on the floor", Mode::kSteppingOverPipe},
};

TEST(CommandWordings, EverydayWordingsOfClearCommandsGiveTheirMode) {
  std::vector<bool> covered(kModeCount, false);
  for (const Wording& w : kWordings) {
    const CommandEvidence e = Model().Understand(w.text);
    EXPECT_EQ(Top(e), w.expected) << "\"" << w.text << "\" -> " << DescribeTop(e.probabilities);
    covered[static_cast<std::size_t>(ModeIndex(w.expected))] = true;
  }
  for (int m = 0; m < kModeCount; ++m)
    EXPECT_TRUE(covered[static_cast<std::size_t>(m)]) << ModeName(ModeAt(m));
}

TEST(CommandWordings, ASpecificWordingIsClear) {
  for (const char* text :
       {"Taking a seat on the bench", "Shinning up the vertical ladder", "Hopping across the hose",
        "Descending the staircase", "Ducking beneath this duct"}) {
    const CommandEvidence e = Model().Understand(text);
    EXPECT_LT(e.vagueness, 0.35) << text;
    EXPECT_GT(e.probabilities[static_cast<std::size_t>(ArgMax(e.probabilities))], 0.5) << text;
  }
  // A generic verb without an object is vaguer.
  EXPECT_GT(Model().Understand("Heading off now").vagueness,
            Model().Understand("Strolling off now").vagueness);
}

TEST(CommandWordings, NegationIsRespected) {
  const CommandEvidence walk = Model().Understand("I'm not sitting down, I'm walking on");
  EXPECT_EQ(Top(walk), Mode::kLevelGround);
  EXPECT_TRUE(walk.negated);
  const CommandEvidence crouch = Model().Understand("Not climbing, just crouching under the beam");
  EXPECT_EQ(Top(crouch), Mode::kLowSpace);
  EXPECT_TRUE(crouch.negated);
  const CommandEvidence stairs = Model().Understand("I won't take the ladder, heading upstairs instead");
  EXPECT_EQ(Top(stairs), Mode::kStairAscension);
}

TEST(CommandWordings, TenseAndPhrasesAreRead) {
  EXPECT_TRUE(Model().Understand("I'm about to clamber up the A-frame").future_tense);
  EXPECT_FALSE(Model().Understand("Clambering up the A-frame").future_tense);
  // The cue quotes the phrase that decided.
  const CommandEvidence e = Model().Understand("Taking a seat on the bench");
  bool named = false;
  for (const auto& c : e.cues) named |= c.find("'taking a seat'") != std::string::npos;
  EXPECT_TRUE(named);
}

// "shin" (to climb by gripping with arms and legs) is in no seed list and
// in no phrase: only WordNet's hypernym chain (shin -> clamber -> climb)
// makes it a climbing verb. Without WordNet the same command is not a climb.
TEST(CommandWordings, AWordOnlyWordNetKnowsIsClassifiedThroughWordNet) {
  ASSERT_TRUE(Model().lexicon().wordnet().available())
      << "the WordNet database (wordnet-base) is not installed";
  const WordConcepts shin = Model().lexicon().wordnet().Classify("shinning");
  EXPECT_TRUE(shin.as_verb.Has(Concept::kClimb));
  EXPECT_EQ(Top(Model().Understand("Shinning up the cat ladder")), Mode::kVerticalLadderUp);

  CommandLexicon::Options no_wordnet;
  no_wordnet.wordnet.use_wordnet = false;
  const CommandModel seeds_only(no_wordnet);
  EXPECT_FALSE(seeds_only.lexicon().wordnet().Classify("shinning").as_verb.Has(Concept::kClimb));
  // Nouns too: a carton is a box, a girder a beam, only through WordNet.
  EXPECT_TRUE(Model().lexicon().wordnet().Classify("cartons").as_noun.Has(Concept::kBox));
  EXPECT_TRUE(Model().lexicon().wordnet().Classify("girder").as_noun.Has(Concept::kOverhead));
  EXPECT_TRUE(seeds_only.lexicon().wordnet().Classify("girder").as_noun.Empty());
}

TEST(CommandWordings, TheNearestSeedDecides) {
  const WordNetClassifier& wn = Model().lexicon().wordnet();
  // WordNet files a ladder under stairs and squatting under sitting; the
  // more specific seed wins.
  EXPECT_TRUE(wn.Classify("ladder").as_noun.Has(Concept::kLadder));
  EXPECT_FALSE(wn.Classify("ladder").as_noun.Has(Concept::kStairs));
  EXPECT_TRUE(wn.Classify("squatting").as_verb.Has(Concept::kBend));
  EXPECT_FALSE(wn.Classify("squatting").as_verb.Has(Concept::kSit));
  // A part counts as its whole.
  EXPECT_TRUE(wn.Classify("stair").as_noun.Has(Concept::kStairs));
  // A rare sense counts only right at its seed: "scale" climbs in its fifth sense.
  EXPECT_TRUE(wn.Classify("scaling").as_verb.Has(Concept::kClimb));
  // Descending is its synonyms only: diving (a kind of descending) is not
  // climbing down.
  EXPECT_TRUE(wn.Classify("descending").as_verb.Has(Concept::kDescend));
  EXPECT_FALSE(wn.Classify("diving").as_verb.Has(Concept::kDescend));
  // Unknown or overlong words have no class.
  EXPECT_TRUE(wn.Classify("zzqx").Empty());
  EXPECT_TRUE(wn.Classify(std::string(200, 'a')).Empty());
}

TEST(CommandWordings, WordsAreLookedUpOncePerModel) {
  const CommandModel model;
  (void)model.Understand("Clambering over the crates");
  const std::size_t after_first = model.lexicon().wordnet().lookups();
  EXPECT_GT(after_first, 0u);
  (void)model.Understand("Clambering over the crates");
  (void)model.Understand("clambering OVER the crates!");
  EXPECT_EQ(model.lexicon().wordnet().lookups(), after_first);
}

TEST(CommandWordings, ConcurrentReadersAgreeWithASequentialOne) {
  std::vector<std::string> texts;
  for (const Wording& w : kWordings) texts.emplace_back(w.text);
  const CommandModel sequential;
  std::vector<ModeDist> expected;
  for (const auto& t : texts) expected.push_back(sequential.Understand(t).probabilities);

  const CommandModel shared;  // cold cache: the threads race on first lookups
  std::vector<std::vector<ModeDist>> got(4);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < got.size(); ++k) {
    threads.emplace_back([&, k] {
      for (std::size_t i = 0; i < texts.size(); ++i) {
        got[k].push_back(shared.Understand(texts[(i + k * 7) % texts.size()]).probabilities);
      }
    });
  }
  for (auto& t : threads) t.join();
  for (std::size_t k = 0; k < got.size(); ++k) {
    for (std::size_t i = 0; i < texts.size(); ++i) EXPECT_EQ(got[k][i], expected[(i + k * 7) % texts.size()]);
  }
}

TEST(CommandWordings, SitePhrasesAddWordsAndAreChecked) {
  auto parsed = ParsePhrases(
      "# site words\n"
      "man basket = ladder, vertical_ladder   # the caged ladder of the silo\n"
      "\n"
      "Scissor Lift = stairs\n");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  ASSERT_EQ(parsed->size(), 2u);
  EXPECT_EQ((*parsed)[1].words, (std::vector<std::string>{"scissor", "lift"}));

  CommandLexicon::Options opts;
  opts.site_phrases = *parsed;
  const CommandModel site(opts);
  EXPECT_EQ(Top(site.Understand("Climbing down the man basket")), Mode::kVerticalLadderDown);
  EXPECT_NE(Top(Model().Understand("Climbing down the man basket")), Mode::kVerticalLadderDown);

  const Status no_eq = ParsePhrases("ok = walk\njust words\n").status();
  EXPECT_EQ(no_eq.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_eq.message().find("line 2"), std::string::npos) << no_eq.message();
  const Status bad_class = ParsePhrases("hoist = elevator").status();
  EXPECT_NE(bad_class.message().find("unknown class 'elevator'"), std::string::npos) << bad_class.message();
  EXPECT_FALSE(ParsePhrases(" = walk").ok());
  EXPECT_FALSE(ParsePhrases("hoist = ").ok());
  for (std::size_t i = 0; i < kConceptCount; ++i) {
    const auto c = static_cast<Concept>(i);
    EXPECT_EQ(ConceptFromName(ConceptName(c)), c);
  }
}

TEST(CommandWordings, TheAgentConfigReadsAPhraseFile) {
  const std::string path = ::testing::TempDir() + "/site_phrases.txt";
  {
    std::ofstream out(path);
    out << "man basket = ladder, vertical_ladder\n";
  }
  auto cfg = ParseAgentConfig("local: {command_phrases_file: " + path + "}");
  ASSERT_TRUE(cfg.ok()) << cfg.status().ToString();
  EXPECT_NE(cfg->local.command_phrases.find("man basket"), std::string::npos);

  {
    std::ofstream out(path);
    out << "man basket = lift\n";
  }
  const Status bad = ParseAgentConfig("local: {command_phrases_file: " + path + "}").status();
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("command_phrases_file"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("unknown class 'lift'"), std::string::npos) << bad.message();
  const Status missing = ParseAgentConfig("local: {command_phrases_file: /nonexistent/phrases.txt}").status();
  EXPECT_NE(missing.message().find("cannot be read"), std::string::npos) << missing.message();
  std::remove(path.c_str());
}

// Without the WordNet database the backend still reads commands, on its
// phrase table and the seeds' own words. Runs in a fresh process (WordNet's
// state is per process) whose WNSEARCHDIR names no database.
TEST(CommandWordingsDeathTest, WithoutTheDatabaseThePhraseTableAndSeedWordsStillWork) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        ::setenv("WNSEARCHDIR", "/nonexistent-wordnet", 1);
        auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
        spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", sink));
        const CommandModel model;
        const CommandModel another;  // the failure is logged once per process
        int said = 0;
        for (const std::string& line : sink->last_formatted()) {
          said += line.find("WordNet database could not be opened") != std::string::npos ? 1 : 0;
        }
        const bool ok =
            said == 1 && !model.lexicon().wordnet().available() && !another.lexicon().wordnet().available() &&
            Top(model.Understand("Taking a seat on the bench")) == Mode::kSittingDown &&
            Top(model.Understand("I'm climbing down the cat ladder")) == Mode::kVerticalLadderDown &&
            Top(model.Understand("Stepping over the pipes")) == Mode::kSteppingOverPipe &&
            !model.lexicon().wordnet().Classify("shinning").as_verb.Has(Concept::kClimb);
        std::fprintf(stderr, ok ? "fallback ok\n" : "fallback wrong\n");
        std::exit(ok ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "fallback ok");
}

}  // namespace
}  // namespace locomem::agent::local
