// `locomem decisions report` end to end: decision records written by the real
// SQLite LTM store (with their events, and alone), the real `locomem` binary
// writing the page, and headless Chromium loading it: the DOM holds one row
// per decision, the page's script ran, no console error, hostile text stayed
// text. Also the usage and output errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "locomem/digest.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/ltm_store.h"
#include "report_records.h"
#include "support/sqlite_edit.h"
#include "support/installed.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::testing {
namespace {

namespace fs = std::filesystem;
using memory::testing::TempDir;

constexpr char kChromium[] = "/usr/bin/chromium";
constexpr double kT0 = 1766644587.0;  // 2025-12-25T06:36:27Z
constexpr int kShiftRecords = 40;

/// A 3x3 grid image as the glasses send it.
std::string GridJpeg() {
  cv::Mat grid(288, 384, CV_8UC3, cv::Scalar(30, 140, 90));
  cv::rectangle(grid, cv::Rect(128, 96, 128, 96), cv::Scalar(20, 20, 200), cv::FILLED);
  std::vector<uchar> bytes;
  cv::imencode(".jpg", grid, bytes);
  return std::string(bytes.begin(), bytes.end());
}

std::size_t Count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

class DecisionReportBrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = dir_.File("ltm.db");
    WriteRecords();
  }

  /// Session shift-7 of namespace site-a: kShiftRecords answers one second
  /// apart, among them every kind the page flags; session other: 5 answers.
  void WriteRecords() {
    auto store = memory::LtmStore::Open(db_);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    for (int i = 0; i < kShiftRecords; ++i) {
      const double t = kT0 + i;
      const Mode mode = i < 15 ? Mode::kLevelGround : (i < 25 ? Mode::kStairDescension : Mode::kLevelGround);
      memory::DecisionRecord r = ReportRecord("ev-" + std::to_string(i), "shift-7", t, mode, 0.5 + 0.01 * i);
      if (i == 15) r = Replaced(r, Mode::kVerticalLadderDown, Mode::kStairDescension);
      if (i == 26) r = Conservative(r, Mode::kConstructionLadderDown);
      // Two answers kept their grid; the second's bytes were altered after it.
      if (i == 15 || i == 26) {
        auto kept = std::make_shared<memory::DecisionInputs>();
        kept->grid = GridJpeg();
        r.grid_sha256 = Sha256Hex(i == 15 ? kept->grid : std::string("other bytes"));
        r.inputs = std::move(kept);
      }
      if (i == 30) r.degraded = true;
      if (i == 33) r.revisions.push_back({Mode::kStairAscension, 0.91, t + 2.5, "openai"});
      if (i == 36) {
        r.command = kHostileCommand;
        r.input = memory::CommandInput::kSpeech;
        r.transcript = kHostileCommand;
        r.audio_sha256 = std::string(64, 'c');
      }
      if (i % 2 == 0) {
        // With its LTM event, in one transaction.
        LtmEvent e = memory::testing::MakeEvent("site-a", memory::testing::Axis(4, i),
                                                memory::testing::Axis(4, i), mode, t);
        e.id = r.event_id;
        e.session_id = r.session_id;
        auto added = (*store)->AddWithDecision(e, r);
        ASSERT_TRUE(added.ok()) << added.status().ToString();
      } else {
        r.ns = "site-a";
        r.condition = memory::DecisionCondition::kNoMem;
        ASSERT_TRUE((*store)->AddDecision(r).ok());
      }
    }
    for (int i = 0; i < 5; ++i) {
      memory::DecisionRecord r = ReportRecord("other-" + std::to_string(i), "other", kT0 + i);
      r.ns = "site-a";
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
    ASSERT_TRUE((*store)->Close().ok());
  }

  /// `locomem decisions --db FILE --namespace site-a ARGS...` (without the
  /// namespace when `root_namespace` is false).
  ChildRun Locomem(const std::vector<std::string>& args, bool root_namespace = true) {
    ChildProcess::Options o;
    o.path = BinaryPath("clients/cli/locomem");
    o.args = {"decisions", "--db", db_};
    if (root_namespace) o.args.insert(o.args.end(), {"--namespace", "site-a"});
    o.args.insert(o.args.end(), args.begin(), args.end());
    return Start(o, std::chrono::seconds(60));
  }

  /// Chromium headless on `page`; `flags` before the URL.
  ChildRun Chromium(const std::vector<std::string>& flags, const std::string& page) {
    ChildProcess::Options o;
    o.path = kChromium;
    o.args = {"--headless=new", "--no-sandbox",
              "--disable-gpu",  "--enable-logging=stderr",
              "--v=0",          "--user-data-dir=" + dir_.File("chromium-profile-" + std::to_string(runs_))};
    o.args.insert(o.args.end(), flags.begin(), flags.end());
    o.args.push_back("file://" + page);
    return Start(o, std::chrono::seconds(120));
  }

  ChildRun Start(const ChildProcess::Options& options, std::chrono::seconds timeout) {
    return RunToExit(options, dir_.File("run" + std::to_string(runs_++)), timeout);
  }

  /// Asserts Chromium's log holds no console message and no uncaught error.
  static void ExpectNoConsoleErrors(const ChildRun& run) {
    EXPECT_EQ(run.err.find("CONSOLE"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("Uncaught"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("Refused to"), std::string::npos) << run.err;  // a CSP violation
  }

  TempDir dir_;
  std::string db_;
  int runs_ = 0;
};

TEST_F(DecisionReportBrowserTest, ChromiumRendersOneRowPerDecisionAndRunsTheScript) {
  LOCOMEM_REQUIRE_INSTALLED(fs::exists(kChromium), "chromium is not installed (apt-get install chromium)");
  const std::string out = dir_.File("report");
  ChildRun report = Locomem({"report", "--session", "shift-7", "--out", out});
  ASSERT_EQ(report.code, 0) << report.out << report.err;
  EXPECT_NE(report.out.find("40 decisions; hash chain intact"), std::string::npos) << report.out;
  const std::string page = out + "/index.html";
  ASSERT_TRUE(fs::exists(page));
  EXPECT_FALSE(fs::exists(page + ".tmp"));

  ChildRun dom = Chromium({"--dump-dom"}, page);
  ASSERT_EQ(dom.code, 0) << dom.err;
  EXPECT_EQ(Count(dom.out, "data-event-id="), static_cast<std::size_t>(kShiftRecords)) << dom.out;
  EXPECT_NE(dom.out.find("data-rendered=\"40\""), std::string::npos) << dom.out.substr(0, 2000);
  EXPECT_EQ(Count(dom.out, "data-guard=\"replaced\""), 1u);
  EXPECT_EQ(Count(dom.out, "data-needs-confirmation=\"true\""), 1u);
  EXPECT_EQ(dom.out.find("other-"), std::string::npos);
  // The hostile command stayed text: neither its script nor its handler ran.
  EXPECT_EQ(dom.out.find("data-pwned=\""), std::string::npos);
  // The kept grid as a thumbnail (the page's CSP allows data: images only).
  EXPECT_EQ(Count(dom.out, "<img class=\"thumb\" src=\"data:image/jpeg;base64,"), 1u) << dom.out;
  EXPECT_EQ(Count(dom.out, "<img"), 1u);
  EXPECT_EQ(Count(dom.out, "kept inputs ALTERED"), 1u);
  EXPECT_NE(dom.out.find("&lt;script&gt;document.body.setAttribute"), std::string::npos);
  EXPECT_NE(dom.out.find(">intact</span>"), std::string::npos);
  ExpectNoConsoleErrors(dom);

  const std::string png = dir_.File("report.png");
  ChildRun shot = Chromium({"--screenshot=" + png, "--window-size=1400,1000", "--hide-scrollbars"}, page);
  ASSERT_EQ(shot.code, 0) << shot.err;
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 20000u);  // a blank page is a few kB
  ExpectNoConsoleErrors(shot);
  // To look at the page and its screenshot: LOCOMEM_REPORT_KEEP=DIR keeps both there.
  if (const char* keep = std::getenv("LOCOMEM_REPORT_KEEP"); keep != nullptr && *keep != '\0') {
    fs::create_directories(keep);
    fs::copy_file(page, fs::path(keep) / "index.html", fs::copy_options::overwrite_existing);
    fs::copy_file(png, fs::path(keep) / "report.png", fs::copy_options::overwrite_existing);
  }
}

TEST_F(DecisionReportBrowserTest, ALongSessionIsPagedAndItsChartSampled) {
  LOCOMEM_REQUIRE_INSTALLED(fs::exists(kChromium), "chromium is not installed (apt-get install chromium)");
  constexpr int kLong = 2100;  // past kReportMaxChartPoints (2000)
  {
    auto store = memory::LtmStore::Open(db_);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    for (int i = 0; i < kLong; ++i) {
      memory::DecisionRecord r = ReportRecord("long-" + std::to_string(i), "long", kT0 + 0.1 * i);
      r.ns = "site-a";
      ASSERT_TRUE((*store)->AddDecision(r).ok());
    }
    ASSERT_TRUE((*store)->Close().ok());
  }
  const std::string out = dir_.File("long");
  ChildRun report = Locomem({"report", "--session", "long", "--out", out});
  ASSERT_EQ(report.code, 0) << report.out << report.err;
  ChildRun dom = Chromium({"--dump-dom"}, out + "/index.html");
  ASSERT_EQ(dom.code, 0) << dom.err;
  EXPECT_EQ(Count(dom.out, "data-event-id="), static_cast<std::size_t>(kLong));
  EXPECT_NE(dom.out.find("data-rendered=\"2100\""), std::string::npos);
  // The script shows the first 200 rows: the others are hidden, the pager is not.
  EXPECT_EQ(Count(dom.out, "data-needs-confirmation=\"false\" hidden=\"\""),
            static_cast<std::size_t>(kLong - 200));
  EXPECT_NE(dom.out.find("page 1 of 11 (200 rows per page)"), std::string::npos);
  EXPECT_NE(dom.out.find("The charts show 2000 of the 2100 listed decisions"), std::string::npos);
  ExpectNoConsoleErrors(dom);
}

TEST_F(DecisionReportBrowserTest, ARangeWithoutDecisionsIsAPageSayingSo) {
  LOCOMEM_REQUIRE_INSTALLED(fs::exists(kChromium), "chromium is not installed (apt-get install chromium)");
  const std::string out = dir_.File("empty");
  ChildRun report =
      Locomem({"report", "--session", "shift-7", "--from", std::to_string(kT0 + 1000), "--out", out});
  ASSERT_EQ(report.code, 0) << report.out << report.err;
  EXPECT_NE(report.out.find("0 decisions (the page says no decisions)"), std::string::npos) << report.out;
  ChildRun dom = Chromium({"--dump-dom"}, out + "/index.html");
  ASSERT_EQ(dom.code, 0) << dom.err;
  EXPECT_EQ(Count(dom.out, "data-event-id="), 0u);
  EXPECT_NE(dom.out.find("id=\"no-decisions\""), std::string::npos) << dom.out;
  EXPECT_NE(dom.out.find("data-rendered=\"0\""), std::string::npos);
  ExpectNoConsoleErrors(dom);
}

TEST_F(DecisionReportBrowserTest, TheRangeSelectsTheRows) {
  const std::string out = dir_.File("range");
  // --namespace after `report` (the file's "default" namespace holds nothing).
  ChildRun report = Locomem({"report", "--namespace", "site-a", "--session", "shift-7", "--from",
                             std::to_string(kT0 + 10), "--to", std::to_string(kT0 + 20), "--out", out},
                            /*root_namespace=*/false);
  ASSERT_EQ(report.code, 0) << report.out << report.err;
  const std::string html = ReadTextFile(out + "/index.html");
  EXPECT_EQ(Count(html, "<tr data-event-id="), 10u);
  EXPECT_NE(html.find("data-event-id='ev-10'"), std::string::npos);
  EXPECT_EQ(html.find("data-event-id='ev-20'"), std::string::npos);
}

TEST_F(DecisionReportBrowserTest, UsageAndOutputErrors) {
  ChildRun no_session = Locomem({"report", "--out", dir_.File("x")});
  EXPECT_EQ(no_session.code, 2);
  EXPECT_NE(no_session.err.find("--session S is required"), std::string::npos) << no_session.err;
  ChildRun no_out = Locomem({"report", "--session", "shift-7"});
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--out DIR is required"), std::string::npos) << no_out.err;

  const std::string file = dir_.File("a-file");
  std::ofstream(file) << "not a directory";
  ChildRun onto_file = Locomem({"report", "--session", "shift-7", "--out", file});
  EXPECT_EQ(onto_file.code, 1);
  EXPECT_NE(onto_file.err.find("FAILED_PRECONDITION"), std::string::npos) << onto_file.err;
  EXPECT_NE(onto_file.err.find("is not a directory"), std::string::npos) << onto_file.err;

  ChildRun under_file = Locomem({"report", "--session", "shift-7", "--out", file + "/sub"});
  EXPECT_EQ(under_file.code, 1);
  EXPECT_NE(under_file.err.find("cannot create --out directory"), std::string::npos) << under_file.err;

  // A directory the tool may not write into (/proc refuses even root).
  ChildRun unwritable = Locomem({"report", "--session", "shift-7", "--out", "/proc/self"});
  EXPECT_EQ(unwritable.code, 1);
  EXPECT_NE(unwritable.err.find("cannot write /proc/self/index.html.tmp"), std::string::npos)
      << unwritable.err;
}

TEST_F(DecisionReportBrowserTest, ABrokenChainIsOnThePageAndExitsThree) {
  // Edit a stored body behind the store's back.
  memory::testing::ExecSql(db_,
                           "UPDATE decisions SET body = replace(body, 'cold-default-1', 'cold-default-2') "
                           "WHERE seq = 3");
  const std::string out = dir_.File("broken");
  ChildRun report = Locomem({"report", "--session", "shift-7", "--out", out});
  EXPECT_EQ(report.code, 3) << report.out << report.err;
  const std::string html = ReadTextFile(out + "/index.html");
  EXPECT_NE(html.find("id='chain'>BROKEN</span>: record seq 3"), std::string::npos);
  EXPECT_EQ(Count(html, "<tr data-event-id="), static_cast<std::size_t>(kShiftRecords));
}

}  // namespace
}  // namespace locomem::testing
