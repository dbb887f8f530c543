// Unit tests of the REST gateway's pure parsers (no network).
#include <gtest/gtest.h>

#include <cctype>

#include "locomem/condition.h"
#include "locomem/prediction/rest_request.h"
#include "locomem/prediction/rest_values.h"
#include "locomem/service/result_convert.h"
#include "locomem/text.h"

namespace locomem::prediction {
namespace {

TEST(Base64, RoundTripsAndAcceptsDataUrlsAndUrlSafeAlphabet) {
  const std::string bytes("\x00\x01\xfe\xffhello world", 15);
  const std::string enc = locomem::text::Base64Encode(bytes);
  auto dec = DecodeBase64(enc, "grid");
  ASSERT_TRUE(dec.ok());
  EXPECT_EQ(*dec, bytes);
  auto url = DecodeBase64("data:image/jpeg;base64," + enc, "grid");
  ASSERT_TRUE(url.ok());
  EXPECT_EQ(*url, bytes);
  auto unpadded = DecodeBase64("aGk", "grid");  // "hi"
  ASSERT_TRUE(unpadded.ok());
  EXPECT_EQ(*unpadded, "hi");
  auto safe = DecodeBase64("-_8", "grid");
  ASSERT_TRUE(safe.ok());
  EXPECT_EQ(*safe, std::string("\xfb\xff", 2));
}

TEST(Base64, RejectsGarbageNamingTheField) {
  auto bad = DecodeBase64("abc$def", "frames[3]");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("frames[3]"), std::string::npos);
  EXPECT_FALSE(DecodeBase64("a", "grid").ok());         // truncated
  EXPECT_FALSE(DecodeBase64("aGk=aGk=", "grid").ok());  // data after padding
  EXPECT_FALSE(DecodeBase64("", "grid").ok());          // empty
  EXPECT_FALSE(DecodeBase64("data:image/png,xyz", "grid").ok());
}

TEST(Timestamp, SecondsAndRfc3339) {
  EXPECT_DOUBLE_EQ(*ParseTimestampText("12.5", "t"), 12.5);
  EXPECT_DOUBLE_EQ(*ParseTimestampText("1970-01-01T00:00:10Z", "t"), 10.0);
  EXPECT_DOUBLE_EQ(*ParseTimestampText("2026-03-01T08:15:30.250Z", "t"), 1772352930.25);
  EXPECT_DOUBLE_EQ(*ParseTimestampText("2026-03-01T09:15:30.250+01:00", "t"), 1772352930.25);
  EXPECT_FALSE(ParseTimestampText("yesterday", "t").ok());
  EXPECT_FALSE(ParseTimestampText("2026-03-01T08:15:30", "t").ok());  // no offset
  EXPECT_FALSE(ParseTimestampText("2026-13-01T08:15:30Z", "t").ok());
  EXPECT_FALSE(ParseTimestampText("-5", "t").ok());
}

TEST(PredictJson, ParsesAllFieldsAndDefaults) {
  auto r = ParsePredictJson(
      R"({"sessionId":"w1","command":"I'm walking","timestamp":"3","grid":"aGk=","condition":"stm","backend":"local",
          "namespace":"site-a","disable_guard":true,"event_id":"e1"})",
      {.now = 99});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->session_id(), "w1");
  EXPECT_EQ(r->timestamp(), 3.0);
  EXPECT_EQ(r->grid(), "hi");
  EXPECT_EQ(r->condition(), v1::STM_ONLY);
  EXPECT_EQ(r->namespace_(), "site-a");
  EXPECT_TRUE(r->disable_guard());
  EXPECT_EQ(r->event_id(), "e1");
  auto d = ParsePredictJson(R"({"session_id":"w2","command":"x","grid":"aGk="})", {.now = 99});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->timestamp(), 99.0);
}

TEST(PredictJson, ASessionIdIsRequired) {
  // No shared fallback session: a body without one is refused.
  auto r = ParsePredictJson(R"({"command":"x","grid":"aGk="})", {.now = 99});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("session_id is required"), std::string::npos) << r.status().ToString();
  auto f = ParsePredictForm({{"grid", "JPEG"}, {"command", "go"}}, {});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(f.status().message().find("session_id is required"), std::string::npos) << f.status().ToString();
}

TEST(PredictJson, RejectsEveryKindOfBadBody) {
  const RestDefaults def;
  for (const char* body :
       {"", "[]", "{", R"({"command":"x"})", R"({"grid":"aGk="})",
        R"({"command":"x","grid":"aGk=","frames":["aGk="]})", R"({"command":1,"grid":"aGk="})",
        R"({"command":"x","grid":5})", R"({"command":"x","grid":"aGk=","timestamp":[1]})",
        R"({"command":"x","grid":"aGk=","timestamp":-1})", R"({"command":"x","grid":"aGk=","x":1})",
        R"({"command":"x","grid":"aGk=","condition":"sometimes"})", R"({"command":"x","frames":"aGk="})",
        R"({"command":"x","grid":"aGk=","disable_guard":"yes"})"}) {
    auto r = ParsePredictJson(body, def);
    EXPECT_FALSE(r.ok()) << body;
    if (!r.ok()) {
      EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << body;
    }
  }
}

// The REST parser reads conditions with the one table (locomem/condition.h):
// it accepts every spelling the agent does, in any case, and nothing else but
// the wire's CONDITION_UNSPECIFIED.
TEST(RestCondition, AcceptsEverySpellingOfTheOneTable) {
  for (const ConditionSpelling& sp : kConditionSpellings) {
    std::string upper(sp.name);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    for (const std::string& given : {std::string(sp.name), upper}) {
      auto rest = ParseConditionName(given);
      ASSERT_TRUE(rest.ok()) << given << ": " << rest.status().ToString();
      EXPECT_EQ(*rest, service::ConditionToProto(sp.value)) << given;
      EXPECT_EQ(agent::ConditionFromName(given), sp.value) << given;
    }
  }
  auto unspecified = ParseConditionName("CONDITION_UNSPECIFIED");
  ASSERT_TRUE(unspecified.ok());
  EXPECT_EQ(*unspecified, v1::CONDITION_UNSPECIFIED);
}

TEST(RestCondition, UnknownNameIsInvalidArgumentNamingTheAcceptedOnes) {
  for (const char* bad : {"sometimes", "none", "full", "stm-ltm", "default", ""}) {
    auto rest = ParseConditionName(bad);
    ASSERT_FALSE(rest.ok()) << bad;
    EXPECT_EQ(rest.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(rest.status().message().find("accepted: " + AcceptedConditionNames()), std::string::npos)
        << rest.status().message();
    EXPECT_FALSE(agent::ConditionFromName(bad).has_value()) << bad;
  }
  auto body = ParsePredictJson(R"({"session_id":"w1","command":"x","grid":"aGk=","condition":"full"})",
                               RestDefaults{});
  ASSERT_FALSE(body.ok());
  EXPECT_EQ(body.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(body.status().message().find("condition: unknown value 'full'; accepted: nomem, stm, stm+ltm"),
            std::string::npos)
      << body.status().message();
}

TEST(RestCondition, PredictBodyTakesAnAliasAsTheProtoCondition) {
  auto r = ParsePredictJson(R"({"session_id":"w1","command":"x","grid":"aGk=","condition":"StmOnly"})",
                            RestDefaults{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->condition(), v1::STM_ONLY);
  auto e = ParsePredictJson(R"({"session_id":"w1","command":"x","grid":"aGk=","condition":"STM_LTM"})",
                            RestDefaults{});
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->condition(), v1::STM_LTM);
}

TEST(PredictForm, GridOrNumberedOrRepeatedFrames) {
  const RestDefaults def;
  auto g = ParsePredictForm(
      {{"grid", "JPEG"}, {"command", "go"}, {"session_id", "w1"}, {"timestamp", "2026-03-01T08:15:30Z"}},
      def);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->grid(), "JPEG");
  std::vector<FormPart> numbered = {{"command", "go"}, {"session_id", "w1"}};
  for (int i = 9; i >= 1; --i) numbered.push_back({"frame" + std::to_string(i), "f" + std::to_string(i)});
  auto n = ParsePredictForm(numbered, def);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  ASSERT_EQ(n->frames_size(), 9);
  EXPECT_EQ(n->frames(0), "f1");
  EXPECT_EQ(n->frames(8), "f9");
  std::vector<FormPart> repeated = {{"command", "go"}, {"sessionId", "w1"}};
  for (int i = 0; i < 9; ++i) repeated.push_back({"frames", "r" + std::to_string(i)});
  auto rep = ParsePredictForm(repeated, def);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(rep->frames(3), "r3");
  const FormPart session{"session_id", "w1"};
  EXPECT_FALSE(
      ParsePredictForm({session, {"command", "go"}, {"frame1", "a"}}, def).ok());  // frames 2..9 missing
  EXPECT_FALSE(ParsePredictForm({session, {"grid", "JPEG"}}, def).ok());           // no command
  EXPECT_FALSE(ParsePredictForm({session, {"grid", "JPEG"}, {"command", "go"}, {"size", "3"}}, def).ok());
  EXPECT_FALSE(ParsePredictForm({session, {"grid", ""}, {"command", "go"}}, def).ok());
}

TEST(FeedbackJson, EnumNamesDisplayNamesAndNumbers) {
  auto a = ParseFeedbackJson(R"({"event_id":"e","confirmed_mode":"STAIR_ASCENSION"})");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->confirmed_mode(), v1::STAIR_ASCENSION);
  auto b = ParseFeedbackJson(R"({"eventId":"e","confirmedMode":"Stepping over Pipe"})");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->confirmed_mode(), v1::STEPPING_OVER_PIPE);
  auto c = ParseFeedbackJson(R"({"event_id":"e","confirmed_mode":3})");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->confirmed_mode(), v1::VERTICAL_LADDER_DOWN_CLIMBING);
  EXPECT_FALSE(ParseFeedbackJson(R"({"event_id":"e","confirmed_mode":13})").ok());
  EXPECT_FALSE(ParseFeedbackJson(R"({"confirmed_mode":"STAIR_ASCENSION"})").ok());
  EXPECT_FALSE(ParseFeedbackJson(R"({"event_id":"e"})").ok());
  EXPECT_FALSE(ParseFeedbackJson(R"({"event_id":"e","confirmed_mode":"STAIR_ASCENSION","x":1})").ok());
}

}  // namespace
}  // namespace locomem::prediction
