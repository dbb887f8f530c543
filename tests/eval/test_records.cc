#include "test_records.h"

#include <algorithm>

namespace locomem::eval {

bool TestTransitionAllowed(Mode from, Mode to) {
  return !(from == Mode::kVerticalLadderUp && to == Mode::kLevelGround);
}

// Records for a synthetic walk, as a run would produce them: the truth from
// the dataset, predictions that are right except for every third event
// (which gets the next mode), one refinement that fixed the answer and one
// guard override per condition. The fields are chosen so that every figure
// is non-trivial; the metric values themselves are checked in metrics_test.
std::vector<EvalRecord> MakeRecords(const Dataset& ds, const std::vector<std::string>& conditions,
                                    int offset) {
  std::vector<EvalRecord> out;
  for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
    std::optional<Mode> prev;
    for (std::size_t i = 0; i < ds.events.size(); ++i) {
      const auto& e = ds.events[i];
      EvalRecord rec;
      rec.id = e.id;
      rec.condition = conditions[ci];
      rec.timestamp = e.start;
      rec.command = e.command;
      rec.command_type = e.command_type;
      rec.true_mode = e.true_mode;
      rec.previous_true_mode = prev;
      const bool wrong = (i + ci + static_cast<std::size_t>(offset)) % 3 == 0;
      rec.predicted_mode = wrong ? ModeAt((ModeIndex(e.true_mode) + 1) % kModeCount) : e.true_mode;
      rec.initial_mode = rec.predicted_mode;
      rec.confidence = wrong ? 0.4 : 0.8;
      rec.vagueness = wrong ? 0.6 : 0.2;
      rec.discrepancy = wrong ? 0.5 : 0.1;
      if (i == 1) {
        rec.refined = true;
        rec.initial_mode = ModeAt((ModeIndex(e.true_mode) + 2) % kModeCount);
      }
      if (i == 2) {
        rec.guard_override = true;
        rec.guard_original_mode = Mode::kLevelGround;
      }
      rec.backend = "local";
      rec.latency_ms = 5.0 + static_cast<double>(i);
      rec.stage_ms = {{"perceive", 3.0 + static_cast<double>(i)}, {"total", 4.0 + static_cast<double>(i)}};
      prev = e.true_mode;
      out.push_back(rec);
    }
  }
  return out;
}

EvalResult MakeResult(const Dataset& ds, const std::vector<std::string>& conditions) {
  EvalResult r;
  r.meta.dataset = ds.dir.string();
  r.meta.dataset_events = static_cast<int>(ds.events.size());
  r.meta.backend = "local";
  r.meta.conditions = conditions;
  r.meta.started_at = "2026-01-01T00:00:00Z";
  r.records = MakeRecords(ds, conditions);
  ComputeFigures(r, TestTransitionAllowed);
  return r;
}

FoldsRunOutput MakeFoldsRun(const Dataset& ds, const FoldPlan& plan,
                            const std::vector<std::string>& conditions) {
  FoldsRunOutput out;
  const bool ltm = std::find(conditions.begin(), conditions.end(), "stm+ltm") != conditions.end();
  for (int b = 0; b < plan.k; ++b) {
    const Dataset block = SubsetDataset(ds, {plan.blocks[static_cast<std::size_t>(b)]});
    const auto add = [&](std::string_view run, const std::vector<std::string>& conds, int offset) {
      FoldRunInfo info;
      info.fold = b + 1;
      info.run = std::string(run);
      info.conditions = conds;
      for (EvalRecord& rec : MakeRecords(block, conds, offset)) {
        rec.fold = b + 1;
        rec.run = std::string(run);
        out.records.push_back(std::move(rec));
      }
      if (run == kCalibratedRun) {
        for (int c : plan.CalibrationBlocks(b)) {
          info.calibration_blocks.push_back(c + 1);
          info.calibration_events += static_cast<int>(plan.blocks[static_cast<std::size_t>(c)].size());
        }
      }
      out.runs.push_back(std::move(info));
    };
    add(kColdRun, conditions, 0);
    if (ltm && !plan.CalibrationBlocks(b).empty()) add(kCalibratedRun, {"stm+ltm"}, 1);
  }
  return out;
}

}  // namespace locomem::eval
