// The stdout table of `locomem eval --folds K`.
#include <cmath>
#include <cstdio>
#include <string>

#include "locomem/eval/fold_figures.h"
#include "locomem/eval/paper.h"

namespace locomem::eval {
namespace {

std::string Format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

std::string Clock(double seconds) {
  const auto ms = static_cast<long long>(std::llround(seconds * 1000.0));
  return Format("%02lld:%02lld:%02lld.%03lld", ms / 3600000, ms / 60000 % 60, ms / 1000 % 60, ms % 1000);
}

std::string Name(const std::string& condition) {
  return std::string(ConditionDisplayName(condition));
}

std::string List(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

// "0.800 (15)" per command type, "-" when the type has no events.
std::string AccuracyByType(const ConditionSummary& s) {
  std::string out;
  for (int i = 0; i < kCommandTypeCount; ++i) {
    const CommandTypeFigures& f = s.by_command_type[static_cast<std::size_t>(i)];
    out += f.accuracy ? Format(" %5.3f (%d)", *f.accuracy, f.support) : std::string("     - (0)");
  }
  return out;
}

std::string FoldRow(const FoldRunFigures& r, const ConditionSummary& s) {
  std::string row = Format("%4d %-11s %-8s %4d %6.3f %6.3f %6.3f %6.3f %6d ", r.info.fold, r.info.run.c_str(),
                           Name(s.condition).c_str(), s.evaluated, s.accuracy, s.weighted.f1, s.brier, s.ece,
                           s.unsafe_transitions);
  row += AccuracyByType(s);
  if (r.info.run == kCalibratedRun) {
    row += Format("   calibrated on block%s %s (%d events)", r.info.calibration_blocks.size() > 1 ? "s" : "",
                  List(r.info.calibration_blocks).c_str(), r.info.calibration_events);
  }
  if (s.errors > 0) row += Format("   errors %d", s.errors);
  return row + Format("   run %.1f s\n", r.info.duration_s);
}

std::string MeanSd(const Spread& s) {
  return s.folds == 0 ? std::string("      -      ") : Format("%.3f ± %.3f", s.mean, s.sd);
}

std::string AggregateRows(const std::string& run, const FoldAggregate& a) {
  std::string out =
      Format("%-22s %-8s %5zu  %s  %s  %s  %s  %s\n", run.c_str(), Name(a.condition).c_str(), a.folds.size(),
             MeanSd(a.accuracy).c_str(), MeanSd(a.weighted_f1).c_str(), MeanSd(a.brier).c_str(),
             MeanSd(a.ece).c_str(), MeanSd(a.unsafe_transitions).c_str());
  const ConditionSummary& p = a.pooled;
  out += Format("%-22s %-8s %5d  %-13.3f  %-13.3f  %-13.3f  %-13.3f  %-13d\n", "", "pooled", p.evaluated,
                p.accuracy, p.weighted.f1, p.brier, p.ece, p.unsafe_transitions);
  return out;
}

}  // namespace

std::string FormatFoldsTable(const FoldsFigures& f) {
  std::string out = Format("Time-ordered cross-validation: %d folds, mode %s, %d events\n", f.plan.k,
                           std::string(FoldsModeName(f.plan.mode)).c_str(), f.events);
  for (const FoldBlockInfo& b : f.blocks) {
    out += Format("  block %d: events %zu-%zu (%zu), %s .. %s\n", b.fold, b.block.begin + 1, b.block.end,
                  b.block.size(), Clock(b.first_start).c_str(), Clock(b.last_start).c_str());
  }
  out += Format("\n%4s %-11s %-8s %4s %6s %6s %6s %6s %6s  %s\n", "fold", "run", "cond", "n", "acc", "F1",
                "Brier", "ECE", "unsafe", "accuracy (n): Clear / Vague / Safety-Critical");
  for (const FoldRunFigures& r : f.runs)
    for (const ConditionSummary& s : r.conditions) out += FoldRow(r, s);

  out += "\nAggregate: mean ± sd over folds, then pooled (all held-out predictions at once)\n";
  out += Format("%-22s %-8s %5s  %-13s  %-13s  %-13s  %-13s  %s\n", "run", "cond", "folds", "acc", "F1",
                "Brier", "ECE", "unsafe");
  for (const FoldAggregate& a : f.cold) out += AggregateRows("cold", a);
  for (const FoldAggregate& a : f.calibrated) out += AggregateRows("calibrated", a);
  if (f.plan.mode == FoldsMode::kForward) {
    for (const FoldAggregate& a : f.cold_on_calibrated_folds)
      if (ConditionReadsLtm(a.condition)) out += AggregateRows("cold (same folds)", a);
  }
  if (!f.calibrated_equals_cold.empty()) {
    std::string names;
    for (const std::string& c : f.calibrated_equals_cold) names += (names.empty() ? "" : ", ") + Name(c);
    out += "calibrated = cold for " + names + ": they never read LTM (not re-run)\n";
  }

  out += "\nAccuracy (n) by command type, pooled: Clear / Vague / Safety-Critical\n";
  for (const FoldAggregate& a : f.cold)
    out += Format("%-22s %-8s", "cold", Name(a.condition).c_str()) + AccuracyByType(a.pooled) + "\n";
  for (const FoldAggregate& a : f.calibrated)
    out += Format("%-22s %-8s", "calibrated", Name(a.condition).c_str()) + AccuracyByType(a.pooled) + "\n";
  return out;
}

}  // namespace locomem::eval
