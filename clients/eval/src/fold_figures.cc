#include "locomem/eval/fold_figures.h"

#include <algorithm>
#include <cmath>

namespace locomem::eval {
namespace {

std::vector<EvalRecord> RecordsOf(const std::vector<EvalRecord>& records, int fold, std::string_view run,
                                  const std::string& condition) {
  std::vector<EvalRecord> out;
  for (const EvalRecord& r : records)
    if (r.fold == fold && r.run == run && r.condition == condition) out.push_back(r);
  return out;
}

// The runs of kind `run` among `folds` that replayed `condition`.
std::vector<const FoldRunFigures*> RunsWith(const std::vector<FoldRunFigures>& runs, std::string_view run,
                                            const std::string& condition, const std::vector<int>& folds) {
  std::vector<const FoldRunFigures*> out;
  for (const FoldRunFigures& f : runs) {
    if (f.info.run != run) continue;
    if (std::find(folds.begin(), folds.end(), f.info.fold) == folds.end()) continue;
    if (std::find(f.info.conditions.begin(), f.info.conditions.end(), condition) != f.info.conditions.end())
      out.push_back(&f);
  }
  return out;
}

const ConditionSummary* SummaryFor(const FoldRunFigures& f, const std::string& condition) {
  for (const ConditionSummary& s : f.conditions)
    if (s.condition == condition) return &s;
  return nullptr;
}

FoldAggregate Aggregate(const std::vector<EvalRecord>& records, const std::vector<FoldRunFigures>& runs,
                        std::string_view run, const std::string& condition, const std::vector<int>& folds,
                        const TransitionAllowed& allowed) {
  FoldAggregate a;
  a.condition = condition;
  std::vector<double> acc, f1, brier, ece, unsafe;
  std::array<std::vector<double>, kCommandTypeCount> type_f1, type_acc;
  for (const FoldRunFigures* f : RunsWith(runs, run, condition, folds)) {
    const ConditionSummary* s = SummaryFor(*f, condition);
    if (s == nullptr || s->evaluated == 0) continue;
    a.folds.push_back(f->info.fold);
    acc.push_back(s->accuracy);
    f1.push_back(s->weighted.f1);
    brier.push_back(s->brier);
    ece.push_back(s->ece);
    unsafe.push_back(s->unsafe_transitions);
    for (std::size_t t = 0; t < static_cast<std::size_t>(kCommandTypeCount); ++t) {
      const CommandTypeFigures& ct = s->by_command_type[t];
      if (ct.weighted) type_f1[t].push_back(ct.weighted->f1);
      if (ct.accuracy) type_acc[t].push_back(*ct.accuracy);
    }
  }
  a.accuracy = SpreadOf(acc);
  a.weighted_f1 = SpreadOf(f1);
  a.brier = SpreadOf(brier);
  a.ece = SpreadOf(ece);
  a.unsafe_transitions = SpreadOf(unsafe);
  for (std::size_t t = 0; t < static_cast<std::size_t>(kCommandTypeCount); ++t) {
    a.f1_by_type[t] = SpreadOf(type_f1[t]);
    a.accuracy_by_type[t] = SpreadOf(type_acc[t]);
  }
  std::vector<EvalRecord> pooled;
  for (int fold : a.folds) {
    std::vector<EvalRecord> part = RecordsOf(records, fold, run, condition);
    pooled.insert(pooled.end(), part.begin(), part.end());
  }
  a.pooled = Summarize(condition, pooled, allowed);
  return a;
}

}  // namespace

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  s.folds = static_cast<int>(values.size());
  if (values.empty()) return s;
  s.mean = Mean(values);
  if (values.size() < 2) return s;
  double ss = 0.0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(values.size() - 1));
  return s;
}

FoldsFigures SummarizeFolds(const Dataset& dataset, const FoldPlan& plan,
                            const std::vector<std::string>& conditions, const FoldsRunOutput& run,
                            const TransitionAllowed& allowed) {
  FoldsFigures f;
  f.plan = plan;
  f.events = static_cast<int>(dataset.events.size());
  f.conditions = conditions;
  for (std::size_t b = 0; b < plan.blocks.size(); ++b) {
    const FoldBlock& block = plan.blocks[b];
    if (block.size() == 0 || block.end > dataset.events.size()) continue;
    const DatasetEvent& first = dataset.events[block.begin];
    const DatasetEvent& last = dataset.events[block.end - 1];
    f.blocks.push_back({static_cast<int>(b) + 1, block, first.id, last.id, first.start, last.start});
  }
  for (const std::string& c : conditions)
    if (!ConditionReadsLtm(c)) f.calibrated_equals_cold.push_back(c);
  for (const FoldRunInfo& info : run.runs) {
    FoldRunFigures r;
    r.info = info;
    for (const std::string& c : info.conditions)
      r.conditions.push_back(Summarize(c, RecordsOf(run.records, info.fold, info.run, c), allowed));
    f.runs.push_back(std::move(r));
  }
  std::vector<int> all_folds, calibrated_folds;
  for (int b = 1; b <= plan.k; ++b) {
    all_folds.push_back(b);
    if (!plan.CalibrationBlocks(b - 1).empty()) calibrated_folds.push_back(b);
  }
  const auto& records = run.records;
  for (const std::string& c : conditions) {
    f.cold.push_back(Aggregate(records, f.runs, kColdRun, c, all_folds, allowed));
    if (ConditionReadsLtm(c))
      f.calibrated.push_back(Aggregate(records, f.runs, kCalibratedRun, c, calibrated_folds, allowed));
    f.cold_on_calibrated_folds.push_back(Aggregate(records, f.runs, kColdRun, c, calibrated_folds, allowed));
  }
  return f;
}

}  // namespace locomem::eval
