// Hand-made evaluation records for the output and fold tests: what a run
// would produce on a synthetic walk, with known right and wrong answers.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "locomem/eval/folds.h"
#include "locomem/eval/result.h"
#include "locomem/synth/synth.h"

namespace locomem::eval {

/// The transition table of these tests: only Vertical Ladder Up -> Level
/// Ground is forbidden.
bool TestTransitionAllowed(Mode from, Mode to);

/// One session per condition over `ds`: the truth from the dataset,
/// predictions right except where (i + condition index + offset) % 3 == 0
/// (then the next mode), one refinement that fixed the answer (event 1) and
/// one guard override (event 2) per condition.
std::vector<EvalRecord> MakeRecords(const Dataset& ds, const std::vector<std::string>& conditions,
                                    int offset = 0);

/// MakeRecords with meta filled and ComputeFigures applied.
EvalResult MakeResult(const Dataset& ds, const std::vector<std::string>& conditions);

/// What RunFolds would return for `plan`: per fold a cold run of
/// `conditions` over its block (offset 0) and, where the plan calibrates the
/// fold and stm+ltm is requested, a calibrated stm+ltm run (offset 1).
FoldsRunOutput MakeFoldsRun(const Dataset& ds, const FoldPlan& plan,
                            const std::vector<std::string>& conditions);

/// A synthetic walk (locomem::synth) of `events` events written to a fresh
/// temp directory (dir_/data) and loaded as ds_; removed after the test.
class SynthWalkTest : public ::testing::Test {
 protected:
  SynthWalkTest(std::string name, int events, int seed)
      : name_(std::move(name)), events_(events), seed_(seed) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("locomem-" + name_ + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    ASSERT_TRUE(
        synth::WriteDataset(dir_ / "data", {.events = events_, .seed = static_cast<std::uint64_t>(seed_)})
            .ok());
    auto ds = LoadDataset(dir_ / "data");
    ASSERT_TRUE(ds.ok()) << ds.status().ToString();
    ds_ = *ds;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  Dataset ds_;

 private:
  std::string name_;
  int events_;
  int seed_;
};

}  // namespace locomem::eval
