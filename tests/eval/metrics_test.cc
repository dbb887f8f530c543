// The metric code against scikit-learn: stored fixtures (made by
// make_fixtures.py) and a live run of Debian's python3-sklearn when present.
#include "locomem/eval/metrics.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "locomem/eval/kde.h"
#include "support/installed.h"

namespace locomem::eval {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kTol = 1e-9;

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void ExpectMatches(const json& expected, const std::vector<int>& yt, const std::vector<int>& yp,
                   const std::vector<double>& conf) {
  SCOPED_TRACE(expected["name"].get<std::string>());
  const ClassificationReport r = Classify(yt, yp);
  for (const char* avg : {"weighted", "macro"}) {
    const AveragedScores& got = std::string(avg) == "weighted" ? r.weighted : r.macro;
    EXPECT_NEAR(got.precision, expected[avg]["precision"].get<double>(), kTol) << avg;
    EXPECT_NEAR(got.recall, expected[avg]["recall"].get<double>(), kTol) << avg;
    EXPECT_NEAR(got.f1, expected[avg]["f1"].get<double>(), kTol) << avg;
  }
  ASSERT_EQ(r.per_class.size(), expected["per_class"].size());
  for (const auto& [label, c] : r.per_class) {
    const json& e = expected["per_class"][std::to_string(label)];
    EXPECT_NEAR(c.precision, e["precision"].get<double>(), kTol) << "class " << label;
    EXPECT_NEAR(c.recall, e["recall"].get<double>(), kTol) << "class " << label;
    EXPECT_NEAR(c.f1, e["f1"].get<double>(), kTol) << "class " << label;
    EXPECT_EQ(c.support, e["support"].get<int>()) << "class " << label;
  }
  EXPECT_NEAR(r.accuracy, expected["accuracy"].get<double>(), kTol);
  std::vector<bool> correct;
  for (std::size_t i = 0; i < yt.size(); ++i) correct.push_back(yt[i] == yp[i]);
  EXPECT_NEAR(BrierScore(conf, correct), expected["brier"].get<double>(), kTol);
  EXPECT_NEAR(ExpectedCalibrationError(conf, correct), expected["ece"].get<double>(), kTol);
}

TEST(EvalMetrics, MatchesStoredSklearnFixtures) {
  const json doc = ReadJson(fs::path(LOCOMEM_SOURCE_DIR) / "tests/eval/fixtures/sklearn_metrics.json");
  ASSERT_GE(doc["cases"].size(), 6u);
  for (const json& c : doc["cases"]) {
    ExpectMatches(c, c["y_true"].get<std::vector<int>>(), c["y_pred"].get<std::vector<int>>(),
                  c["confidence"].get<std::vector<double>>());
  }
}

TEST(EvalMetrics, MatchesLiveSklearn) {
  const fs::path python = "/usr/bin/python3";
  LOCOMEM_REQUIRE_INSTALLED(
      fs::exists(python) && std::system("/usr/bin/python3 -c 'import sklearn, numpy' >/dev/null 2>&1") == 0,
      "Debian's /usr/bin/python3 with sklearn and numpy is not installed "
      "(apt-get install python3-sklearn); the stored fixtures still cover the metrics");
  // Fresh random vectors, so the live check covers more than the fixtures.
  std::mt19937 rng(7);
  json cases = json::array();
  std::vector<std::tuple<std::vector<int>, std::vector<int>, std::vector<double>>> inputs;
  for (int k = 0; k < 8; ++k) {
    const int n = 5 + static_cast<int>(rng() % 200);
    const int classes = 1 + static_cast<int>(rng() % 12);
    std::vector<int> yt, yp;
    std::vector<double> conf;
    for (int i = 0; i < n; ++i) {
      yt.push_back(static_cast<int>(rng() % classes));
      yp.push_back(rng() % 3 == 0 ? static_cast<int>(rng() % 12) : yt.back());
      conf.push_back(static_cast<double>(rng() % 10001) / 10000.0);
    }
    cases.push_back(
        {{"name", "live_" + std::to_string(k)}, {"y_true", yt}, {"y_pred", yp}, {"confidence", conf}});
    inputs.emplace_back(yt, yp, conf);
  }
  const fs::path dir = fs::temp_directory_path() / ("locomem-eval-sklearn-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  { std::ofstream(dir / "cases.json") << cases.dump(); }
  const std::string cmd =
      "/usr/bin/python3 " + (fs::path(LOCOMEM_SOURCE_DIR) / "tests/eval/make_fixtures.py").string() +
      " --cases " + (dir / "cases.json").string() + " --out " + (dir / "out.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const json out = ReadJson(dir / "out.json");
  ASSERT_EQ(out["cases"].size(), inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    ExpectMatches(out["cases"][i], std::get<0>(inputs[i]), std::get<1>(inputs[i]), std::get<2>(inputs[i]));
  }
  fs::remove_all(dir);
}

TEST(EvalMetrics, NeverPredictedClassHasZeroPrecisionAndCountsInWeights) {
  // Class 2 is never predicted: precision 0 (zero_division=0), recall 0, and
  // its support still weighs in the weighted average.
  const ClassificationReport r = Classify({0, 0, 2, 2}, {0, 0, 0, 0});
  ASSERT_EQ(r.per_class.count(2), 1u);
  EXPECT_EQ(r.per_class.at(2).precision, 0.0);
  EXPECT_EQ(r.per_class.at(2).recall, 0.0);
  EXPECT_EQ(r.per_class.at(2).support, 2);
  EXPECT_NEAR(r.weighted.recall, 0.5, kTol);
  EXPECT_NEAR(r.weighted.precision, 0.25, kTol);  // (0.5*2 + 0*2) / 4
}

TEST(EvalMetrics, OneClassOnlyAndEmptyInput) {
  const ClassificationReport one = Classify({3, 3, 3}, {3, 3, 3});
  EXPECT_EQ(one.per_class.size(), 1u);
  EXPECT_EQ(one.weighted.f1, 1.0);
  EXPECT_EQ(one.macro.f1, 1.0);
  const ClassificationReport empty = Classify({}, {});
  EXPECT_EQ(empty.count, 0);
  EXPECT_EQ(empty.weighted.f1, 0.0);
  EXPECT_TRUE(empty.per_class.empty());
  EXPECT_EQ(BrierScore({}, {}), 0.0);
  EXPECT_EQ(ExpectedCalibrationError({}, {}), 0.0);
}

TEST(EvalMetrics, CalibrationByDefinition) {
  // conf 0.9 right, 0.9 wrong -> bin 9: acc 0.5, conf 0.9 -> |0.4| * 2/4;
  // conf 0.2 wrong, 0.2 wrong -> bin 2: acc 0, conf 0.2 -> 0.2 * 2/4.
  const std::vector<double> conf = {0.9, 0.9, 0.2, 0.2};
  const std::vector<bool> ok = {true, false, false, false};
  EXPECT_NEAR(ExpectedCalibrationError(conf, ok), 0.5 * 0.4 + 0.5 * 0.2, kTol);
  EXPECT_NEAR(BrierScore(conf, ok), (0.01 + 0.81 + 0.04 + 0.04) / 4.0, kTol);
  // A confidence of exactly 1.0 falls in the last bin.
  EXPECT_NEAR(ExpectedCalibrationError({1.0}, {true}), 0.0, kTol);
}

TEST(EvalMetrics, ConfusionMatrixAndPercentiles) {
  const auto m = ConfusionMatrix({0, 1, 1, 2}, {0, 1, 2, 2}, 3);
  EXPECT_EQ(m[0][0], 1);
  EXPECT_EQ(m[1][1], 1);
  EXPECT_EQ(m[1][2], 1);
  EXPECT_EQ(m[2][2], 1);
  // numpy.percentile([1,2,3,4], [50, 90]) = [2.5, 3.7]
  EXPECT_NEAR(Percentile({4, 1, 3, 2}, 50), 2.5, kTol);
  EXPECT_NEAR(Percentile({4, 1, 3, 2}, 90), 3.7, kTol);
  EXPECT_EQ(Percentile({}, 50), 0.0);
}

TEST(EvalMetrics, KdeIntegratesToAboutOneAndPeaksAtTheData) {
  const std::vector<double> samples = {0.4, 0.5, 0.5, 0.6};
  const auto grid = Linspace(-1.0, 2.0, 3001);
  const auto d = GaussianKde(samples, grid);
  double integral = 0.0;
  for (double v : d) integral += v * 0.001;
  EXPECT_NEAR(integral, 1.0, 1e-3);
  const auto peak = std::max_element(d.begin(), d.end()) - d.begin();
  EXPECT_NEAR(grid[static_cast<std::size_t>(peak)], 0.5, 0.01);
  // scipy: std(ddof=1) * n^(-1/5)
  EXPECT_NEAR(ScottBandwidth(samples), 0.0816496580927726 * std::pow(4.0, -0.2), 1e-12);
}

}  // namespace
}  // namespace locomem::eval
