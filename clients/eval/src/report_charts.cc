#include "report_charts.h"

#include "locomem/eval/kde.h"
#include "locomem/eval/paper.h"
#include "locomem/eval/svg.h"

namespace locomem::eval::internal {
namespace {

std::string Display(const std::string& c) {
  return std::string(ConditionDisplayName(c));
}

std::vector<std::string> ModeAbbrs() {
  std::vector<std::string> v;
  for (Mode m : kAllModes) v.emplace_back(ModeAbbreviation(m));
  return v;
}

}  // namespace

std::string ConditionColour(const std::string& condition) {
  if (condition == "nomem") return "#d62728";
  if (condition == "stm") return "#ff7f0e";
  if (condition == "stm+ltm") return "#1f77b4";
  return "#7f7f7f";
}

std::string F1ByCommandTypeChart(const EvalResult& r) {
  svg::BarChartSpec spec;
  spec.title = "Weighted F1 by command type";
  spec.y_label = "F1";
  spec.y_max = 1.0;
  for (int i = 0; i < kCommandTypeCount; ++i) {
    spec.categories.emplace_back(CommandTypeName(static_cast<CommandType>(i)));
  }
  for (const auto& s : r.summaries) {
    svg::Series series{Display(s.condition), ConditionColour(s.condition), {}};
    for (const auto& f : s.by_command_type) {
      series.values.push_back(f.weighted ? std::optional<double>(f.weighted->f1) : std::nullopt);
    }
    spec.series.push_back(std::move(series));
  }
  // The paper's figures as hatched-grey reference series.
  for (const auto& p : kPaperRows) {
    bool ran = false;
    for (const auto& s : r.summaries) ran = ran || s.condition == p.condition;
    if (!ran) continue;
    spec.series.push_back(
        {"paper " + std::string(ConditionDisplayName(p.condition)),
         p.condition == "nomem" ? "#e8a0a0" : (p.condition == "stm" ? "#f5c79a" : "#9cc2e0"),
         {p.f1_clear, p.f1_vague, p.f1_safety_critical}});
  }
  return svg::BarChart(spec);
}

std::vector<std::string> ConfusionHeatmaps(const EvalResult& r) {
  std::vector<std::string> out;
  for (const auto& s : r.summaries) {
    svg::HeatmapSpec spec;
    spec.title = "Confusion matrix, " + Display(s.condition);
    spec.row_labels = ModeAbbrs();
    spec.col_labels = ModeAbbrs();
    spec.counts = s.confusion;
    out.push_back(svg::Heatmap(spec));
  }
  return out;
}

std::string ErrorRateByClassChart(const EvalResult& r) {
  svg::BarChartSpec spec;
  spec.title = "Error rate by true class (1 - recall)";
  spec.y_label = "error rate";
  spec.y_max = 1.0;
  spec.width = 900;
  spec.categories = ModeAbbrs();
  for (const auto& s : r.summaries) {
    svg::Series series{Display(s.condition), ConditionColour(s.condition), {}};
    for (const auto& c : s.per_class) {
      series.values.push_back(c.support > 0 ? std::optional<double>(1.0 - c.recall) : std::nullopt);
    }
    spec.series.push_back(std::move(series));
  }
  return svg::BarChart(spec);
}

std::vector<std::pair<std::string, std::vector<std::string>>> ScoreKdePlots(const EvalResult& r) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  const std::vector<double> grid = Linspace(0.0, 1.0, 101);
  for (const auto& s : r.summaries) {
    std::vector<std::string> plots;
    for (const char* score : {"confidence", "vagueness", "discrepancy"}) {
      std::vector<double> right, wrong;
      for (const auto& rec : r.records) {
        if (rec.condition != s.condition || !rec.ok()) continue;
        const std::string sc = score;
        const double v =
            sc == "confidence" ? rec.confidence : (sc == "vagueness" ? rec.vagueness : rec.discrepancy);
        (rec.correct() ? right : wrong).push_back(v);
      }
      svg::LinePlotSpec spec;
      spec.title = std::string(score) + " (" + Display(s.condition) + ")";
      spec.x_label = score;
      if (!right.empty()) {
        spec.curves.push_back(
            {"correct (n=" + std::to_string(right.size()) + ")", "#2ca02c", grid, GaussianKde(right, grid)});
      }
      if (!wrong.empty()) {
        spec.curves.push_back({"incorrect (n=" + std::to_string(wrong.size()) + ")", "#d62728", grid,
                               GaussianKde(wrong, grid)});
      }
      plots.push_back(svg::LinePlot(spec));
    }
    out.emplace_back(s.condition, std::move(plots));
  }
  return out;
}

std::string RefinementOutcomeChart(const EvalResult& r) {
  svg::BarChartSpec spec;
  spec.title = "Refinement outcomes per condition";
  spec.y_label = "events";
  spec.value_decimals = 0;
  spec.categories = {"refined", "correct after", "correct before", "fixed", "broken"};
  for (const auto& s : r.summaries) {
    spec.series.push_back(
        {Display(s.condition),
         ConditionColour(s.condition),
         {double(s.refined.count), double(s.refined.correct), double(s.refined.initial_correct),
          double(s.refined.fixed), double(s.refined.broken)}});
  }
  return svg::BarChart(spec);
}

std::string RefinementComparisonChart(const EvalResult& r) {
  svg::BarChartSpec spec;
  spec.title = "Events refined in a condition: correct under each condition";
  spec.y_label = "events";
  spec.value_decimals = 0;
  std::vector<std::string> conds;
  for (const auto& s : r.summaries) conds.push_back(s.condition);
  for (const auto& c : r.refinements) spec.categories.push_back("refined in " + Display(c.refined_in));
  for (const std::string& cond : conds) {
    svg::Series series{"correct under " + Display(cond), ConditionColour(cond), {}};
    for (const auto& c : r.refinements) {
      const auto it = c.correct_by_condition.find(cond);
      series.values.push_back(it == c.correct_by_condition.end() ? std::nullopt
                                                                 : std::optional<double>(it->second));
    }
    spec.series.push_back(std::move(series));
  }
  svg::Series total{"refined", "#7f7f7f", {}};
  for (const auto& c : r.refinements) total.values.push_back(double(c.count));
  spec.series.insert(spec.series.begin(), std::move(total));
  return svg::BarChart(spec);
}

}  // namespace locomem::eval::internal
