// End-to-end, in-process: the real Pipeline (local backend, local embedders,
// EmbeddedMemory on fresh SQLite files) replays a synthetic walk under the
// three conditions; figures, JSON and report come out of the real run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "locomem/eval/inprocess_predictor.h"
#include "locomem/eval/json_output.h"
#include "locomem/eval/report.h"
#include "locomem/eval/runner.h"
#include "locomem/synth/synth.h"

namespace locomem::eval {
namespace {

namespace fs = std::filesystem;

class InProcessEval : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("locomem-eval-e2e-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    ASSERT_TRUE(synth::WriteDataset(dir_ / "data", {.events = 18, .seed = 21}).ok());
    ASSERT_TRUE(synth::WriteDataset(dir_ / "calib", {.events = 10, .seed = 22}).ok());
    auto ds = LoadDataset(dir_ / "data");
    ASSERT_TRUE(ds.ok()) << ds.status().ToString();
    ds_ = *ds;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<InProcessPredictor> MakePredictor(const std::string& calibrate = "") {
    InProcessConfig cfg;
    cfg.agent.backend = agent::BackendKind::kLocal;
    cfg.calibrate_dir = calibrate;
    cfg.work_dir = dir_ / "work";
    auto p = InProcessPredictor::Create(cfg);
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? std::move(p).value() : nullptr;
  }

  fs::path dir_;
  Dataset ds_;
};

TEST_F(InProcessEval, ReplaysAllThreeConditionsAndReports) {
  auto predictor = MakePredictor();
  ASSERT_NE(predictor, nullptr);
  RunOptions ro;
  int progress_calls = 0;
  ro.on_progress = [&](const Progress& p) {
    ++progress_calls;
    EXPECT_LE(p.done, p.total);
  };
  auto run = RunEval(ds_, *predictor, ro);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_FALSE(run->interrupted);
  ASSERT_EQ(run->records.size(), 3 * ds_.events.size());
  EXPECT_EQ(progress_calls, static_cast<int>(3 * ds_.events.size()));
  for (const auto& r : run->records) {
    EXPECT_TRUE(r.ok()) << r.id << ": " << r.error;
    EXPECT_EQ(r.backend, "local");
    EXPECT_GE(r.confidence, 0.0);
    EXPECT_LE(r.confidence, 1.0);
    if (r.condition == "nomem" || r.condition == "stm") {
      EXPECT_FALSE(r.refined) << r.condition << " never refines";
    }
  }
  EvalResult result;
  result.meta.dataset = ds_.dir.string();
  result.meta.dataset_events = static_cast<int>(ds_.events.size());
  result.meta.backend = "local";
  result.meta.conditions = ro.conditions;
  result.records = run->records;
  const agent::SafetyGuard& guard = predictor->guard();
  ComputeFigures(result, [&guard](Mode a, Mode b) { return guard.Allowed(a, b); });
  ASSERT_EQ(result.summaries.size(), 3u);
  for (const auto& s : result.summaries) {
    EXPECT_EQ(s.evaluated, static_cast<int>(ds_.events.size()));
    EXPECT_EQ(s.errors, 0);
    EXPECT_GE(s.weighted.f1, 0.0);
    EXPECT_LE(s.weighted.f1, 1.0);
    EXPECT_EQ(s.transitions_checked, static_cast<int>(ds_.events.size()) - 1);
    EXPECT_EQ(s.latency_ms.at("client_total").count, static_cast<int>(ds_.events.size()));
  }
  ASSERT_TRUE(WriteReport(dir_ / "report", result).ok());
  std::ifstream in(dir_ / "report" / "report.html");
  std::stringstream html;
  html << in.rdbuf();
  for (const char* id :
       {"ablation", "by-command-type", "confusion", "distributions", "refinement", "latency"}) {
    EXPECT_NE(html.str().find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  // The temp databases are gone once the predictor is done.
  predictor.reset();
  std::size_t leftover = 0;
  if (fs::exists(dir_ / "work"))
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "work")) ++leftover;
  EXPECT_EQ(leftover, 0u);
}

TEST_F(InProcessEval, CalibrationImportsTheLabelledWalkBeforeStmLtm) {
  auto predictor = MakePredictor((dir_ / "calib").string());
  ASSERT_NE(predictor, nullptr);
  ASSERT_TRUE(predictor->BeginCondition("nomem").ok());
  EXPECT_EQ(predictor->calibration_events(), 0) << "NoMem does not read LTM, so it is not calibrated";
  ASSERT_TRUE(predictor->BeginCondition("stm+ltm").ok());
  EXPECT_EQ(predictor->calibration_events(), 10);
  EvalRecord rec;
  std::ifstream img(ds_.events[0].image_path, std::ios::binary);
  std::stringstream bytes;
  bytes << img.rdbuf();
  ASSERT_TRUE(predictor->Predict(ds_.events[0], bytes.str(), rec).ok());
  EXPECT_TRUE(rec.predicted_mode.has_value());
  ASSERT_TRUE(predictor->EndCondition().ok());
}

TEST_F(InProcessEval, StopFlagEndsTheRunCleanly) {
  auto predictor = MakePredictor();
  ASSERT_NE(predictor, nullptr);
  std::atomic<bool> stop{false};
  RunOptions ro;
  ro.stop = &stop;
  ro.on_progress = [&](const Progress& p) {
    if (p.condition == "stm" && p.done == 5) stop = true;
  };
  auto run = RunEval(ds_, *predictor, ro);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_TRUE(run->interrupted);
  EXPECT_EQ(run->records.size(), ds_.events.size() + 5);
}

TEST_F(InProcessEval, UnbuildableBackendIsRejected) {
  InProcessConfig cfg;
  cfg.agent.backend = agent::BackendKind::kOpenAi;
  cfg.agent.llm.max_tokens = 0;
  cfg.work_dir = dir_ / "work";
  auto p = InProcessPredictor::Create(cfg);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace locomem::eval
