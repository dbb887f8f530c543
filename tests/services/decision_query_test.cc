// The decision list's page tokens and REST query parameters, without a
// server: what round-trips, and what is refused naming the parameter.
#include <gtest/gtest.h>

#include "locomem/prediction/decision_page_token.h"
#include "locomem/prediction/rest_decisions.h"

namespace locomem::prediction {
namespace {

memory::DecisionQuery Query() {
  memory::DecisionQuery q;
  q.ns = "default";
  q.session_id = "worker-1";
  q.from = 10.5;
  return q;
}

TEST(DecisionPageToken, RoundTripsForTheSameFiltersOnly) {
  const std::string token = EncodeDecisionPageToken(42, Query());
  EXPECT_EQ(token.find_first_of("+/="), std::string::npos) << token;  // URL-safe as it is
  auto seq = DecodeDecisionPageToken(token, Query());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(*seq, 42);
  // Paging itself (after_seq, limit) is not a filter.
  memory::DecisionQuery paged = Query();
  paged.after_seq = 7;
  paged.limit = 3;
  EXPECT_TRUE(DecodeDecisionPageToken(token, paged).ok());

  auto differs = [&](auto change) {
    memory::DecisionQuery q = Query();
    change(q);
    const auto s = DecodeDecisionPageToken(token, q).status();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message().rfind("page_token:", 0), 0u) << s.message();
  };
  differs([](memory::DecisionQuery& q) { q.ns = "site-b"; });
  differs([](memory::DecisionQuery& q) { q.session_id.reset(); });
  differs([](memory::DecisionQuery& q) { q.session_id = ""; });
  differs([](memory::DecisionQuery& q) { q.from = 10.25; });
  differs([](memory::DecisionQuery& q) { q.to = 20; });
  differs([](memory::DecisionQuery& q) { q.mode = Mode::kLevelGround; });
  differs([](memory::DecisionQuery& q) { q.needs_confirmation = false; });
  differs([](memory::DecisionQuery& q) { q.principal = "gw-a"; });

  for (const char* forged : {"", "x", "not-a-token", "AAAAAAAAAAAAAAAAAAAAAAAAAAAA", "////"}) {
    EXPECT_EQ(DecodeDecisionPageToken(forged, Query()).status().code(), StatusCode::kInvalidArgument)
        << forged;
  }
  std::string altered = token;
  altered[5] = altered[5] == 'A' ? 'B' : 'A';
  EXPECT_EQ(DecodeDecisionPageToken(altered, Query()).status().code(), StatusCode::kInvalidArgument);
}

TEST(DecisionListQuery, ParsesEveryParameter) {
  auto r = ParseDecisionListQuery({{"namespace", "site-a"},
                                   {"session_id", "w1"},
                                   {"from", "100"},
                                   {"to", "1970-01-01T00:03:20Z"},
                                   {"mode", "LGN"},
                                   {"needs_confirmation", "true"},
                                   {"page_token", "tok"},
                                   {"page_size", "7"}});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->ns, "site-a");
  EXPECT_EQ(r->session_id, "w1");
  EXPECT_EQ(r->from, 100.0);
  EXPECT_EQ(r->to, 200.0);
  EXPECT_EQ(r->mode, Mode::kLevelGround);
  EXPECT_EQ(r->needs_confirmation, true);
  EXPECT_EQ(r->page_token, "tok");
  EXPECT_EQ(r->page_size, 7);
  EXPECT_EQ(ParseDecisionListQuery({{"mode", "5"}})->mode, Mode::kLevelGround);
  EXPECT_EQ(ParseDecisionListQuery({{"mode", "Level-Ground Navigation"}})->mode, Mode::kLevelGround);
  // An empty value is the parameter left out.
  auto empty = ParseDecisionListQuery({{"session_id", ""}, {"mode", ""}});
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->session_id);
  EXPECT_FALSE(empty->mode);
}

TEST(DecisionListQuery, RefusesNamingTheParameter) {
  const std::pair<QueryParams, std::string> cases[] = {
      {{{"mode", "13"}}, "mode:"},
      {{{"mode", "walking"}}, "mode:"},
      {{{"from", "-5"}}, "from:"},
      {{{"to", "tomorrow"}}, "to:"},
      {{{"needs_confirmation", "1"}}, "needs_confirmation:"},
      {{{"page_size", "ten"}}, "page_size:"},
      {{{"page_size", "5x"}}, "page_size:"},
      {{{"limit", "5"}}, "limit:"},
      {{{"page_size", "1"}, {"page_size", "2"}}, "page_size:"},
  };
  for (const auto& [params, prefix] : cases) {
    const Status s = ParseDecisionListQuery(params).status();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << prefix;
    EXPECT_EQ(s.message().rfind(prefix, 0), 0u) << s.message();
  }
  EXPECT_EQ(ParseDecisionGetQuery({{"session_id", "w1"}}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseDecisionGetQuery({{"namespace", "site-a"}}), "site-a");
}

}  // namespace
}  // namespace locomem::prediction
