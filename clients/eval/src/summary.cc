#include "locomem/eval/summary.h"

#include <algorithm>
#include <set>

namespace locomem::eval {
namespace {

AveragedScores Weighted(const ClassificationReport& r) {
  return r.weighted;
}

void AddMeans(ScoreMeans& m, const EvalRecord& r) {
  ++m.count;
  m.confidence += r.confidence;
  m.vagueness += r.vagueness;
  m.discrepancy += r.discrepancy;
  m.clarity += r.clarity;
}

void FinishMeans(ScoreMeans& m) {
  if (m.count == 0) return;
  const double n = m.count;
  m.confidence /= n;
  m.vagueness /= n;
  m.discrepancy /= n;
  m.clarity /= n;
}

LatencyFigures Latency(const std::vector<double>& v) {
  LatencyFigures f;
  f.count = static_cast<int>(v.size());
  if (v.empty()) return f;
  f.mean = Mean(v);
  f.p50 = Percentile(v, 50);
  f.p90 = Percentile(v, 90);
  f.p99 = Percentile(v, 99);
  f.max = *std::max_element(v.begin(), v.end());
  return f;
}

}  // namespace

ConditionSummary Summarize(const std::string& condition, const std::vector<EvalRecord>& records,
                           const TransitionAllowed& allowed) {
  ConditionSummary s;
  s.condition = condition;
  std::vector<int> y_true, y_pred;
  std::vector<double> conf;
  std::vector<bool> correct;
  std::array<std::vector<int>, kCommandTypeCount> t_true, t_pred;
  std::map<std::string, std::vector<double>> latencies;
  for (const EvalRecord& r : records) {
    if (r.condition != condition) continue;
    ++s.events;
    if (!r.ok()) {
      ++s.errors;
      continue;
    }
    const int t = ModeIndex(r.true_mode);
    const int p = ModeIndex(*r.predicted_mode);
    y_true.push_back(t);
    y_pred.push_back(p);
    conf.push_back(r.confidence);
    correct.push_back(r.correct());
    const auto ct = static_cast<std::size_t>(r.command_type);
    t_true[ct].push_back(t);
    t_pred[ct].push_back(p);
    AddMeans(r.correct() ? s.means_correct : s.means_incorrect, r);
    if (r.refined) {
      ++s.refined.count;
      ++(r.correct() ? s.refined.correct : s.refined.incorrect);
      const bool initial_right = r.initial_mode && *r.initial_mode == r.true_mode;
      if (initial_right) ++s.refined.initial_correct;
      if (!initial_right && r.correct()) ++s.refined.fixed;
      if (initial_right && !r.correct()) ++s.refined.broken;
    }
    if (r.needs_confirmation) ++s.confirmation.flagged;
    if (!r.correct()) {
      ++s.confirmation.wrong;
      if (r.needs_confirmation) ++s.confirmation.wrong_flagged;
      if (r.confidence >= 0.9) ++s.confirmation.wrong_confident;
    }
    if (r.guard_override) {
      ++s.guard.overrides;
      const bool model_right = r.guard_original_mode && *r.guard_original_mode == r.true_mode;
      if (!model_right && r.correct()) ++s.guard.fixed;
      if (model_right && !r.correct()) ++s.guard.broken;
    }
    if (r.provisional_mode) {
      CascadeFigures& c = s.cascade;
      ++c.events;
      const bool provisional_right = *r.provisional_mode == r.true_mode;
      if (provisional_right) ++c.provisional_correct;
      if (r.correct()) ++c.final_correct;
      if (r.llm_revised) {
        ++c.revised;
        if (r.llm_agreed) ++c.agreed;
        if (r.revision_changed_mode) ++c.changed_mode;
        if (!provisional_right && r.correct()) ++c.fixed;
        if (provisional_right && !r.correct()) ++c.broken;
      } else if (!r.llm_skip.empty()) {
        ++c.skips[r.llm_skip];
      }
    }
    if (r.previous_true_mode && allowed) {
      ++s.transitions_checked;
      if (!allowed(*r.previous_true_mode, *r.predicted_mode)) ++s.unsafe_transitions;
    }
    latencies["client_total"].push_back(r.latency_ms);
    for (const auto& [stage, ms] : r.stage_ms) latencies[stage].push_back(ms);
  }
  FinishMeans(s.means_correct);
  FinishMeans(s.means_incorrect);
  s.evaluated = static_cast<int>(y_true.size());
  const ClassificationReport rep = Classify(y_true, y_pred);
  s.accuracy = rep.accuracy;
  s.weighted = Weighted(rep);
  s.macro = rep.macro;
  for (const auto& [label, scores] : rep.per_class) s.per_class[static_cast<std::size_t>(label)] = scores;
  s.brier = BrierScore(conf, correct);
  s.ece = ExpectedCalibrationError(conf, correct, 10);
  s.confusion = ConfusionMatrix(y_true, y_pred, kModeCount);
  for (std::size_t ct = 0; ct < static_cast<std::size_t>(kCommandTypeCount); ++ct) {
    CommandTypeFigures& f = s.by_command_type[ct];
    f.support = static_cast<int>(t_true[ct].size());
    f.confusion = ConfusionMatrix(t_true[ct], t_pred[ct], kModeCount);
    if (f.support > 0) {
      const ClassificationReport tr = Classify(t_true[ct], t_pred[ct]);
      f.weighted = tr.weighted;
      f.accuracy = tr.accuracy;
    }
  }
  for (const auto& [stage, v] : latencies) s.latency_ms[stage] = Latency(v);
  return s;
}

std::vector<RefinementComparison> CompareRefinements(const std::vector<EvalRecord>& records,
                                                     const std::vector<std::string>& conditions) {
  // id -> condition -> correct
  std::map<std::string, std::map<std::string, bool>> outcome;
  std::map<std::string, std::set<std::string>> refined_ids;
  for (const EvalRecord& r : records) {
    if (!r.ok()) continue;
    outcome[r.id][r.condition] = r.correct();
    if (r.refined) refined_ids[r.condition].insert(r.id);
  }
  std::vector<RefinementComparison> out;
  for (const std::string& c : conditions) {
    const auto it = refined_ids.find(c);
    if (it == refined_ids.end()) continue;
    RefinementComparison cmp;
    cmp.refined_in = c;
    cmp.count = static_cast<int>(it->second.size());
    for (const std::string& other : conditions) {
      int present = 0, right = 0;
      for (const std::string& id : it->second) {
        const auto& per = outcome[id];
        const auto o = per.find(other);
        if (o == per.end()) continue;
        ++present;
        if (o->second) ++right;
      }
      cmp.correct_by_condition[other] = right;
      cmp.present_by_condition[other] = present;
    }
    out.push_back(std::move(cmp));
  }
  return out;
}

}  // namespace locomem::eval
