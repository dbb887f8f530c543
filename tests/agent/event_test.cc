// ValidateEventFields: every kind of bad scalar input is named.
#include "locomem/agent/event.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace locomem::agent {
namespace {

std::string Msg(const std::string& sid, double ts, const std::string& cmd) {
  return ValidateEventFields(sid, ts, cmd).message();
}

TEST(EventTest, AcceptsAnOrdinaryEvent) {
  EXPECT_TRUE(ValidateEventFields("worker-7", 81.5, "I'm climbing down the ladder.").ok());
  EXPECT_TRUE(ValidateEventFields("site:a.b_c@x", 0.0, "Ich steige die Leiter hinunter — jetzt").ok());
}

TEST(EventTest, RejectsBadSessionIds) {
  EXPECT_EQ(Msg("", 1, "go"), "session_id is required (it is empty): name the worker session");
  EXPECT_NE(Msg(std::string(129, 'a'), 1, "go").find("more than 128"), std::string::npos);
  EXPECT_NE(Msg("bad id", 1, "go").find("outside [A-Za-z0-9._:@-]"), std::string::npos);
  EXPECT_NE(Msg("bad/id", 1, "go").find("outside"), std::string::npos);
}

TEST(EventTest, RejectsBadTimestamps) {
  EXPECT_EQ(Msg("s", std::nan(""), "go"), "timestamp is not a finite number");
  EXPECT_EQ(Msg("s", std::numeric_limits<double>::infinity(), "go"), "timestamp is not a finite number");
  EXPECT_NE(Msg("s", -1.0, "go").find("timestamp is negative"), std::string::npos);
}

TEST(EventTest, RejectsBadCommands) {
  EXPECT_EQ(Msg("s", 1, ""), "command is empty");
  EXPECT_EQ(Msg("s", 1, "  \t\n "), "command is empty");
  EXPECT_NE(Msg("s", 1, std::string(kMaxCommandBytes + 1, 'a')).find("more than the limit of 2000"),
            std::string::npos);
  EXPECT_TRUE(ValidateEventFields("s", 1, std::string(kMaxCommandBytes, 'a')).ok());
  EXPECT_NE(Msg("s", 1, "bad \xC3\x28 utf8").find("not valid UTF-8 (at byte 4)"), std::string::npos);
  EXPECT_NE(Msg("s", 1, "overlong \xC0\xAF").find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(Msg("s", 1, "surrogate \xED\xA0\x80").find("not valid UTF-8"), std::string::npos);
  EXPECT_NE(Msg("s", 1, std::string("nul\0byte", 8)).find("control character"), std::string::npos);
  EXPECT_EQ(ValidateEventFields("s", 1, "").code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace locomem::agent
