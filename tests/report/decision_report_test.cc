// The decision report's renderer (clients/cli/decision_report.h) as a pure
// function: hostile text is escaped, one row per record, guard vetoes and
// confirmations are marked, long sessions are sampled and capped.
#include "decision_report.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "decision_report_chart.h"
#include "report_records.h"
#include "report_thumbnails.h"

namespace locomem::cli {
namespace {

using testing::Conservative;
using testing::kHostileCommand;
using testing::Replaced;
using testing::ReportRecord;

std::size_t Count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

ReportInput Input(std::vector<memory::DecisionRecord> records) {
  ReportInput in;
  in.ns = "site-a";
  in.session = "shift-7";
  in.chain.intact = true;
  in.chain.records = static_cast<std::int64_t>(records.size());
  in.chain.head_seq = in.chain.records;
  in.chain.head_sha256 = std::string(64, 'f');
  in.tool_version = "0.1.0";
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].seq = static_cast<std::int64_t>(i) + 1;
    records[i].record_sha256 = std::string(64, 'b');
  }
  in.records = std::move(records);
  return in;
}

TEST(DecisionReport, EscapesHostileText) {
  auto r = ReportRecord("e1\"'><script>x</script>", "shift-7", 1766644587.0);
  r.command = kHostileCommand;
  r.transcript = "<b>heard</b> & said";
  r.recognizer = "<i>asr</i>";
  r.backend = "<svg onload=alert(1)>";
  r.timings = {{"<stage>", 1.0}};
  r.revisions.push_back({Mode::kStairDescension, 0.7, 1766644588.0, "<openai>"});
  ReportInput in = Input({r});
  in.session = "<script>alert('session')</script>";
  in.ns = "ns\"<x>";
  in.chain.intact = false;
  in.chain.first_break = memory::ChainBreak{"ns", 3, "<e3>", "its hash does not match <edited>"};
  const std::string html = RenderDecisionReport(in);

  // The page's own script is the only one; no hostile element survives.
  EXPECT_EQ(Count(html, "<script"), 1u) << html;
  EXPECT_EQ(Count(html, "<img"), 0u);
  EXPECT_EQ(Count(html, "<b>heard"), 0u);
  EXPECT_EQ(Count(html, "<i>asr"), 0u);
  EXPECT_EQ(Count(html, "<svg onload"), 0u);
  EXPECT_EQ(Count(html, "<stage>"), 0u);
  EXPECT_EQ(Count(html, "<openai>"), 0u);
  EXPECT_EQ(Count(html, "<e3>"), 0u);
  EXPECT_EQ(Count(html, "<edited>"), 0u);
  EXPECT_NE(html.find("&lt;script&gt;document.body.setAttribute(&#39;data-pwned&#39;,&#39;1&#39;)"),
            std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;heard&lt;/b&gt; &amp; said"), std::string::npos);
  EXPECT_NE(html.find("data-event-id='e1&quot;&#39;&gt;&lt;script&gt;x&lt;/script&gt;'"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(&#39;session&#39;)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("BROKEN"), std::string::npos);
}

TEST(DecisionReport, HtmlEscapeReplacesEveryMarkupCharacter) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(HtmlEscape("plain text 123"), "plain text 123");
}

TEST(DecisionReport, OneRowPerRecordAndTheHeader) {
  std::vector<memory::DecisionRecord> records;
  for (int i = 0; i < 37; ++i) records.push_back(ReportRecord("e" + std::to_string(i), "shift-7", 100.0 + i));
  const std::string html = RenderDecisionReport(Input(records));
  EXPECT_EQ(Count(html, "<tr data-event-id="), 37u);
  EXPECT_NE(html.find("<span id='decision-count'>37</span>"), std::string::npos);
  EXPECT_NE(html.find("id='chain'>intact</span>"), std::string::npos);
  EXPECT_NE(html.find("locomem 0.1.0"), std::string::npos);
  EXPECT_NE(html.find("1970-01-01T00:01:40.000Z (100.000 s)"), std::string::npos);
  EXPECT_NE(html.find("inputs not kept"), std::string::npos);
  EXPECT_NE(html.find("grid <code title='" + std::string(64, 'a') + "'>aaaaaaaaaaaa</code>"),
            std::string::npos);
  // 42 ms from received to answered.
  EXPECT_NE(html.find("<b>42.0 ms</b>"), std::string::npos);
  // Every mode's exact name labels the timeline.
  for (Mode m : kAllModes) EXPECT_NE(html.find(std::string(ModeName(m)) + "</text>"), std::string::npos);
  // Nothing is fetched.
  EXPECT_EQ(Count(html, "http://"), 0u);
  EXPECT_EQ(Count(html, "https://"), 0u);
  EXPECT_EQ(Count(html, " src="), 0u);
}

TEST(DecisionReport, MarksGuardVetoesConfirmationsDegradedAndRevisions) {
  auto replaced = Replaced(ReportRecord("veto", "s", 2.0), Mode::kStairDescension, Mode::kLevelGround);
  auto conservative = Conservative(ReportRecord("careful", "s", 3.0), Mode::kVerticalLadderDown);
  auto degraded = ReportRecord("slow", "s", 4.0);
  degraded.degraded = true;
  auto revised = ReportRecord("later", "s", 5.0);
  revised.revisions.push_back({Mode::kStairAscension, 0.9, 6.0, "openai"});
  const std::string html = RenderDecisionReport(
      Input({ReportRecord("plain", "s", 1.0), replaced, conservative, degraded, revised}));
  EXPECT_EQ(Count(html, "data-guard='replaced' data-needs-confirmation='false' class='replaced'"), 1u);
  EXPECT_EQ(Count(html, "data-guard='conservative' data-needs-confirmation='true' class='conservative'"), 1u);
  EXPECT_EQ(Count(html, "data-needs-confirmation='true'"), 1u);
  EXPECT_EQ(Count(html, "<span class='badge b-replaced'>replaced</span>"), 1u);
  EXPECT_EQ(Count(html, "<span class='badge b-confirm'>needs confirmation</span>"), 1u);
  EXPECT_EQ(Count(html, "<span class='badge b-degraded'>degraded</span>"), 1u);
  EXPECT_EQ(Count(html, "<span class='badge b-revised'>SAsc</span>"), 1u);
  // The chart's tooltips say what happened.
  EXPECT_NE(html.find("guard replaced Stair Descension"), std::string::npos);
  EXPECT_NE(html.find("guard conservative instead of Vertical Ladder Down Climbing; needs confirmation"),
            std::string::npos);
  EXPECT_NE(html.find("revised to Stair Ascension"), std::string::npos);
  EXPECT_NE(html.find("guard replaced 1, guard conservative 1, needs confirmation 1, degraded 1, revised 1"),
            std::string::npos);
}

TEST(DecisionReport, NoDecisionsStillMakesAPage) {
  ReportInput in = Input({});
  in.from = 10.0;
  in.to = 20.0;
  const std::string html = RenderDecisionReport(in);
  EXPECT_NE(html.find("id='no-decisions'"), std::string::npos);
  EXPECT_EQ(Count(html, "data-event-id="), 0u);
  EXPECT_NE(html.find("<span id='decision-count'>0</span>"), std::string::npos);
  EXPECT_NE(html.find("1970-01-01T00:00:20.000Z (20.000 s) (exclusive)"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(DecisionReport, LongSessionsSampleTheChartAndNameTheRowsLeftOut) {
  std::vector<memory::DecisionRecord> records;
  for (int i = 0; i < 3000; ++i) {
    auto r = ReportRecord("e" + std::to_string(i), "s", 1000.0 + i);
    if (i % 300 == 7) r.needs_confirmation = true;
    records.push_back(r);
  }
  ReportInput in = Input(records);
  in.records_left_out = 12;
  const std::string html = RenderDecisionReport(in);
  EXPECT_EQ(Count(html, "<tr data-event-id="), 3000u);
  EXPECT_NE(html.find("id='chart-sampled'>The charts show 2000 of the 3000 listed decisions"),
            std::string::npos);
  EXPECT_NE(html.find("id='rows-left-out'>The table lists the first 3000 decisions; 12 more match"),
            std::string::npos);
  EXPECT_NE(html.find("<span id='decision-count'>3012</span>"), std::string::npos);
}

TEST(DecisionReport, ChartSampleKeepsEveryFlaggedDecisionInOrder) {
  std::vector<memory::DecisionRecord> records;
  for (int i = 0; i < 500; ++i) {
    auto r = ReportRecord("e" + std::to_string(i), "s", i);
    if (i % 50 == 3) r = Replaced(r, Mode::kStairDescension, Mode::kLevelGround);
    records.push_back(r);
  }
  std::vector<const memory::DecisionRecord*> sorted;
  for (const auto& r : records) sorted.push_back(&r);
  const auto drawn = report_detail::ChartSample(sorted, 100);
  ASSERT_EQ(drawn.size(), 100u);
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    flagged += report_detail::FlagsOf(*drawn[i]).replaced;
    if (i > 0) {
      EXPECT_LT(drawn[i - 1]->capture_time, drawn[i]->capture_time);
    }
  }
  EXPECT_EQ(flagged, 10u);
  EXPECT_EQ(report_detail::ChartSample(sorted, 1000).size(), 500u);
}

TEST(DecisionReport, KeptInputsShowAThumbnailAndAlteredOnesSaySo) {
  std::vector<memory::DecisionRecord> records;
  for (int i = 0; i < 3; ++i)
    records.push_back(ReportRecord("ev-" + std::to_string(i), "shift-7", 100.0 + i));
  records[1].event_id = "ev-<1>";
  ReportInput in = Input(records);
  in.thumbnails["ev-<1>"] = ReportThumbnail{"\xff\xd8jpeg", "frame 1 of 9", false};
  in.thumbnails["ev-2"] = ReportThumbnail{"", "", true};
  in.thumbnails_left_out = 4;
  const std::string page = RenderDecisionReport(in);
  EXPECT_EQ(Count(page, "<img class='thumb' src='data:image/jpeg;base64,/9hqcGVn'"), 1u) << page;
  EXPECT_NE(page.find("alt='frame 1 of 9 of ev-&lt;1&gt;'"), std::string::npos);
  EXPECT_EQ(Count(page, "kept inputs ALTERED"), 1u);
  EXPECT_EQ(Count(page, "inputs not kept"), 1u);
  EXPECT_NE(page.find("id='thumbnails-left-out'>4 more decisions"), std::string::npos);
}

TEST(ReportThumbnails, AreSmallJpegsOfTheGridOrOfTheFirstFrame) {
  cv::Mat grid(288, 384, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<uchar> encoded;
  ASSERT_TRUE(cv::imencode(".jpg", grid, encoded));
  const std::string jpeg(encoded.begin(), encoded.end());
  auto t = MakeThumbnail(jpeg);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->caption, "the 3x3 grid");
  const cv::Mat back = cv::imdecode(std::vector<uchar>(t->jpeg.begin(), t->jpeg.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 240);
  EXPECT_EQ(back.rows, 180);
  // Nine frames sent one by one: the first of them.
  std::string frames;
  for (int i = 0; i < 9; ++i) frames += jpeg;
  EXPECT_EQ(MakeThumbnail(frames)->caption, "frame 1 of 9");
  EXPECT_EQ(MakeThumbnail("not an image").status().code(), StatusCode::kInvalidArgument);
}

TEST(DecisionReport, UtcIso8601) {
  EXPECT_EQ(UtcIso8601(0.0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(UtcIso8601(1766644587.125), "2025-12-25T06:36:27.125Z");
  EXPECT_EQ(UtcIso8601(59.9996), "1970-01-01T00:01:00.000Z");
}

}  // namespace
}  // namespace locomem::cli
