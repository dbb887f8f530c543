// The one table of memory-condition names (locomem/condition.h): what it
// accepts, and how an unknown name is reported. The readers of condition names
// (agent config, REST, predict, eval, loadgen) call it; their own tests check
// that they accept exactly these spellings.
#include "locomem/condition.h"

#include <gtest/gtest.h>

#include <cctype>
#include <string>

namespace locomem {
namespace {

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// The docs and tests name conditions by these spellings (canonical names,
// proto enum names NO_MEM / STM_ONLY / STM_LTM, display name STMOnly): a change
// of the table is a change of what users may type, so it shows here.
TEST(ConditionNames, AcceptedSpellingsAreTheDocumentedOnes) {
  std::string all;
  for (const ConditionSpelling& s : kConditionSpellings) all += std::string(s.name) + " ";
  EXPECT_EQ(all, "nomem stm stm+ltm no_mem stm_only stm_ltm stmonly ");
  EXPECT_EQ(AcceptedConditionNames(),
            "nomem, stm, stm+ltm (aliases, any case: no_mem, stm_only, stm_ltm, stmonly)");
}

TEST(ConditionNames, EverySpellingNamesItsConditionInAnyCase) {
  for (const ConditionSpelling& s : kConditionSpellings) {
    EXPECT_EQ(ConditionFromName(s.name), s.value) << s.name;
    EXPECT_EQ(ConditionFromName(Upper(s.name)), s.value) << s.name;
    EXPECT_EQ(ConditionFromName("  " + std::string(s.name) + "\n"), s.value) << s.name;
    auto parsed = ParseCondition(s.name);
    ASSERT_TRUE(parsed.ok()) << s.name;
    EXPECT_EQ(*parsed, s.value);
  }
  EXPECT_EQ(ConditionFromName("NoMem"), Condition::kNoMem);
  EXPECT_EQ(ConditionFromName("STMOnly"), Condition::kStmOnly);
  EXPECT_EQ(ConditionFromName("STM+LTM"), Condition::kStmLtm);
}

TEST(ConditionNames, CanonicalNamesRoundTrip) {
  for (Condition c : {Condition::kNoMem, Condition::kStmOnly, Condition::kStmLtm})
    EXPECT_EQ(ConditionFromName(ConditionName(c)), c);
  EXPECT_EQ(ConditionName(Condition::kNoMem), "nomem");
  EXPECT_EQ(ConditionName(Condition::kStmOnly), "stm");
  EXPECT_EQ(ConditionName(Condition::kStmLtm), "stm+ltm");
}

TEST(ConditionNames, UnknownNameIsInvalidArgumentListingTheAcceptedNames) {
  for (const char* bad : {"", "ltm", "none", "full", "stm-ltm", "stm ltm", "condition_unspecified"}) {
    EXPECT_FALSE(ConditionFromName(bad).has_value()) << bad;
    auto parsed = ParseCondition(bad, "--conditions");
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(parsed.status().message(), "--conditions: unknown value '" + std::string(bad) +
                                             "'; accepted: " + AcceptedConditionNames());
  }
  // A long name from a request body is cut in the message.
  const std::string long_name(500, 'x');
  EXPECT_LT(ParseCondition(long_name).status().message().size(), 200u);
}

}  // namespace
}  // namespace locomem
