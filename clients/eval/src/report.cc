#include "locomem/eval/report.h"

#include <cstdio>
#include <sstream>

#include "locomem/eval/json_output.h"
#include "locomem/eval/paper.h"
#include "locomem/eval/svg.h"
#include "report_charts.h"

namespace locomem::eval {
namespace {

using svg::Escape;

std::string F(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string Opt(const std::optional<double>& v, int decimals = 3) {
  return v ? F(*v, decimals) : "n/a";
}
std::string Display(const std::string& c) {
  return std::string(ConditionDisplayName(c));
}

constexpr const char* kCss =
    "body{font-family:sans-serif;margin:24px;max-width:1100px;color:#222}"
    "table{border-collapse:collapse;margin:8px 0 16px}th,td{border:1px solid #ccc;padding:3px 8px;"
    "text-align:right}th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}"
    ".paper{color:#777;font-style:italic}.charts{display:flex;flex-wrap:wrap;gap:12px}"
    "section{margin-bottom:28px}h2{border-bottom:1px solid #ddd}.note{color:#555;font-size:90%}";

void AblationTable(std::ostringstream& o, const EvalResult& r) {
  o << "<table><tr><th>condition</th><th>n</th><th>accuracy</th><th>precision</th><th>recall</th><th>F1</th>"
       "<th>macro F1</th><th>Brier</th><th>ECE</th></tr>";
  for (const auto& s : r.summaries) {
    o << "<tr><td>" << Escape(Display(s.condition)) << "</td><td>" << s.evaluated << "</td><td>"
      << F(s.accuracy) << "</td><td>" << F(s.weighted.precision) << "</td><td>" << F(s.weighted.recall)
      << "</td><td>" << F(s.weighted.f1) << "</td><td>" << F(s.macro.f1) << "</td><td>" << F(s.brier)
      << "</td><td>" << F(s.ece) << "</td></tr>";
    if (const auto p = PaperRowFor(s.condition)) {
      o << "<tr class=\"paper\"><td>paper " << Escape(Display(s.condition))
        << "</td><td>226</td><td></td><td>" << F(p->precision, 2) << "</td><td>" << F(p->recall, 2)
        << "</td><td>" << F(p->f1, 2) << "</td><td></td><td>" << F(p->brier) << "</td><td>" << F(p->ece)
        << "</td></tr>";
    }
  }
  o << "</table>";
}

void ByTypeTable(std::ostringstream& o, const EvalResult& r) {
  o << "<table><tr><th>condition</th>";
  for (int i = 0; i < kCommandTypeCount; ++i)
    o << "<th>" << CommandTypeName(static_cast<CommandType>(i)) << " F1 (n)</th>";
  o << "</tr>";
  for (const auto& s : r.summaries) {
    o << "<tr><td>" << Escape(Display(s.condition)) << "</td>";
    for (const auto& f : s.by_command_type) {
      o << "<td>" << Opt(f.weighted ? std::optional<double>(f.weighted->f1) : std::nullopt) << " ("
        << f.support << ")</td>";
    }
    o << "</tr>";
    if (const auto p = PaperRowFor(s.condition)) {
      o << "<tr class=\"paper\"><td>paper " << Escape(Display(s.condition)) << "</td><td>"
        << F(p->f1_clear, 2) << "</td><td>" << F(p->f1_vague, 2) << "</td><td>" << F(p->f1_safety_critical, 2)
        << "</td></tr>";
    }
  }
  o << "</table>";
}

void PerClassTable(std::ostringstream& o, const EvalResult& r) {
  o << "<table><tr><th>mode</th><th>support</th>";
  for (const auto& s : r.summaries) o << "<th>" << Escape(Display(s.condition)) << " P / R / F1</th>";
  o << "</tr>";
  for (Mode m : kAllModes) {
    const auto i = static_cast<std::size_t>(ModeIndex(m));
    const int support = r.summaries.empty() ? 0 : r.summaries.front().per_class[i].support;
    o << "<tr><td>" << Escape(std::string(ModeName(m))) << " (" << ModeAbbreviation(m) << ")</td><td>"
      << support << "</td>";
    for (const auto& s : r.summaries) {
      const auto& c = s.per_class[i];
      o << "<td>" << F(c.precision, 2) << " / " << F(c.recall, 2) << " / " << F(c.f1, 2) << "</td>";
    }
    o << "</tr>";
  }
  o << "</table>";
}

void SafetyAndLatency(std::ostringstream& o, const EvalResult& r) {
  o << "<section id=\"safety\"><h2>Safety</h2><table><tr><th>condition</th><th>guard overrides</th>"
       "<th>override fixed</th><th>override broke</th><th>unsafe transitions</th><th>transitions checked</th>"
       "<th>errors</th></tr>";
  for (const auto& s : r.summaries) {
    o << "<tr><td>" << Escape(Display(s.condition)) << "</td><td>" << s.guard.overrides << "</td><td>"
      << s.guard.fixed << "</td><td>" << s.guard.broken << "</td><td>" << s.unsafe_transitions << "</td><td>"
      << s.transitions_checked << "</td><td>" << s.errors << "</td></tr>";
  }
  o << "</table><p class=\"note\">An unsafe transition is a predicted mode that the safety guard's "
       "transition "
       "table forbids after the true previous mode.</p></section>";
  o << "<section id=\"latency\"><h2>Latency (ms)</h2><table><tr><th>condition</th><th>stage</th><th>n</th>"
       "<th>mean</th><th>p50</th><th>p90</th><th>p99</th><th>max</th></tr>";
  for (const auto& s : r.summaries) {
    for (const auto& [stage, f] : s.latency_ms) {
      o << "<tr><td>" << Escape(Display(s.condition)) << "</td><td>" << Escape(stage) << "</td><td>"
        << f.count << "</td><td>" << F(f.mean, 2) << "</td><td>" << F(f.p50, 2) << "</td><td>" << F(f.p90, 2)
        << "</td><td>" << F(f.p99, 2) << "</td><td>" << F(f.max, 2) << "</td></tr>";
    }
  }
  o << "</table></section>";
}

}  // namespace

std::string RenderHtmlReport(const EvalResult& r) {
  std::ostringstream o;
  const RunMetadata& m = r.meta;
  o << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>locomem "
       "evaluation</title><style>"
    << kCss << "</style></head><body><h1>locomem evaluation</h1>";
  o << "<section id=\"run\"><h2>Run</h2><table>"
    << "<tr><td>dataset</td><td>" << Escape(m.dataset) << " (" << m.dataset_events << " events)</td></tr>"
    << "<tr><td>backend</td><td>" << Escape(m.backend) << "</td></tr>"
    << "<tr><td>mode</td><td>" << (m.target.empty() ? "in-process" : Escape("service " + m.target))
    << "</td></tr>"
    << "<tr><td>safety guard</td><td>" << (m.guard_enabled ? "on" : "off") << "</td></tr>"
    << "<tr><td>calibration</td><td>"
    << (m.calibrated_from.empty()
            ? "none"
            : Escape(m.calibrated_from + " (" + std::to_string(m.calibration_events) + " events)"))
    << "</td></tr><tr><td>started</td><td>" << Escape(m.started_at) << ", " << F(m.duration_s, 1)
    << " s</td></tr>"
    << "<tr><td>complete</td><td>" << (m.interrupted ? "no: interrupted (partial figures)" : "yes")
    << "</td></tr>"
    << "</table></section>";
  o << "<section id=\"ablation\"><h2>Ablation (weighted precision / recall / F1, calibration)</h2>";
  AblationTable(o, r);
  o << "<p class=\"note\">Grey rows: the paper's published figures (gpt-4o, 226 events of the full session). "
       "Measured rows use the dataset above; they are comparable in definition, not in data.</p></section>";
  o << "<section id=\"by-command-type\"><h2>F1 by command type</h2>" << internal::F1ByCommandTypeChart(r);
  ByTypeTable(o, r);
  o << "</section>";
  o << "<section id=\"confusion\"><h2>Confusion matrices</h2><div class=\"charts\">";
  for (const auto& h : internal::ConfusionHeatmaps(r)) o << h;
  o << "</div></section>";
  o << "<section id=\"error-rate\"><h2>Error rate by class</h2>" << internal::ErrorRateByClassChart(r)
    << "</section>";
  o << "<section id=\"per-class\"><h2>Per-class precision / recall / F1</h2>";
  PerClassTable(o, r);
  o << "</section>";
  o << "<section id=\"distributions\"><h2>Score distributions by correctness (Gaussian KDE)</h2>";
  for (const auto& [cond, plots] : internal::ScoreKdePlots(r)) {
    o << "<h3>" << Escape(Display(cond)) << "</h3><div class=\"charts\">";
    for (const auto& p : plots) o << p;
    o << "</div>";
  }
  o << "</section>";
  o << "<section id=\"refinement\"><h2>Refinement</h2>" << internal::RefinementOutcomeChart(r);
  if (!r.refinements.empty()) o << internal::RefinementComparisonChart(r);
  o << "<p class=\"note\">Paper: of " << kPaperRefined << " events refined in STM+LTM, "
    << kPaperRefinedCorrect << " ended correct (" << kPaperRefinedCorrectNoMem
    << " under NoMem).</p></section>";
  SafetyAndLatency(o, r);
  o << "<footer class=\"note\">Generated by locomem eval (JSON schema version " << kSchemaVersion
    << "). All charts are inline SVG; the page loads nothing from the network.</footer></body></html>\n";
  return o.str();
}

std::string RenderMarkdownSummary(const EvalResult& r) {
  std::ostringstream o;
  const RunMetadata& m = r.meta;
  o << "# locomem evaluation\n\n"
    << "- dataset: `" << m.dataset << "` (" << m.dataset_events << " events)\n"
    << "- backend: " << m.backend << (m.target.empty() ? ", in-process" : ", service " + m.target) << "\n"
    << "- safety guard: " << (m.guard_enabled ? "on" : "off") << "\n"
    << "- calibration: " << (m.calibrated_from.empty() ? "none" : m.calibrated_from) << "\n"
    << (m.interrupted ? "- **interrupted: partial figures**\n" : "") << "\n## Ablation\n\n"
    << "| condition | n | accuracy | precision | recall | F1 | Brier | ECE | paper P / R / F1 / Brier / ECE "
       "|\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : r.summaries) {
    o << "| " << Display(s.condition) << " | " << s.evaluated << " | " << F(s.accuracy) << " | "
      << F(s.weighted.precision) << " | " << F(s.weighted.recall) << " | " << F(s.weighted.f1) << " | "
      << F(s.brier) << " | " << F(s.ece) << " | ";
    if (const auto p = PaperRowFor(s.condition)) {
      o << F(p->precision, 2) << " / " << F(p->recall, 2) << " / " << F(p->f1, 2) << " / " << F(p->brier)
        << " / " << F(p->ece);
    }
    o << " |\n";
  }
  o << "\n## Weighted F1 by command type\n\n| condition | Clear | Vague | Safety-Critical | paper |\n"
    << "|---|---|---|---|---|\n";
  for (const auto& s : r.summaries) {
    o << "| " << Display(s.condition);
    for (const auto& f : s.by_command_type) {
      o << " | " << Opt(f.weighted ? std::optional<double>(f.weighted->f1) : std::nullopt)
        << " (n=" << f.support << ")";
    }
    o << " | ";
    if (const auto p = PaperRowFor(s.condition)) {
      o << F(p->f1_clear, 2) << " / " << F(p->f1_vague, 2) << " / " << F(p->f1_safety_critical, 2);
    }
    o << " |\n";
  }
  o << "\n## Refinement, guard and safety\n\n"
    << "| condition | refined | correct | incorrect | fixed | broken | guard overrides | unsafe transitions "
       "|\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : r.summaries) {
    o << "| " << Display(s.condition) << " | " << s.refined.count << " | " << s.refined.correct << " | "
      << s.refined.incorrect << " | " << s.refined.fixed << " | " << s.refined.broken << " | "
      << s.guard.overrides << " | " << s.unsafe_transitions << " |\n";
  }
  for (const auto& c : r.refinements) {
    o << "\nOf the " << c.count << " events refined in " << Display(c.refined_in) << ":";
    for (const auto& [cond, n] : c.correct_by_condition) {
      o << " " << n << " correct under " << Display(cond) << ";";
    }
    o << "\n";
  }
  o << "\n(paper: " << kPaperRefined << " refined in STM+LTM, " << kPaperRefinedCorrect << " correct, "
    << kPaperRefinedCorrectNoMem << " under NoMem)\n\n## Latency (ms, client_total)\n\n"
    << "| condition | p50 | p90 | p99 |\n|---|---|---|---|\n";
  for (const auto& s : r.summaries) {
    const auto it = s.latency_ms.find("client_total");
    if (it == s.latency_ms.end()) continue;
    o << "| " << Display(s.condition) << " | " << F(it->second.p50, 2) << " | " << F(it->second.p90, 2)
      << " | " << F(it->second.p99, 2) << " |\n";
  }
  o << "\nFull figures: report.html, and `--json` (schema version " << kSchemaVersion << ").\n";
  return o.str();
}

Status WriteReport(const std::filesystem::path& dir, const EvalResult& result) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Internal("cannot create report directory " + dir.string() + ": " + ec.message());
  LOCOMEM_RETURN_IF_ERROR(WriteTextFile(dir / "report.html", RenderHtmlReport(result)));
  return WriteTextFile(dir / "summary.md", RenderMarkdownSummary(result));
}

}  // namespace locomem::eval
