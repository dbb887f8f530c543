#include "decision_report_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>

#include "decision_report.h"
#include "locomem/modes.h"

namespace locomem::cli::report_detail {
namespace {

using memory::DecisionRecord;

// Geometry in SVG user units; the SVG scales to the page width (viewBox).
constexpr double kWidth = 1200;
constexpr double kLeft = 250;  // room for "Construction Ladder Down Climbing"
constexpr double kRight = 50;  // room for the last tick's label
constexpr double kTop = 64;    // the legend's two rows
constexpr double kBand = 24;
constexpr double kAxis = 44;
constexpr int kTicks = 6;

constexpr const char* kBlue = "#1f5fbf";
constexpr const char* kRed = "#c62828";
constexpr const char* kOrange = "#e67e00";
constexpr const char* kGrey = "#616161";
constexpr const char* kPurple = "#7b1fa2";

/// Capture time to x over [t0, t1] (a single instant is widened to 2 s).
struct TimeScale {
  double t0 = 0;
  double t1 = 1;
  explicit TimeScale(const std::vector<const DecisionRecord*>& drawn) {
    if (drawn.empty()) return;
    t0 = drawn.front()->capture_time;
    t1 = drawn.back()->capture_time;
    if (t1 - t0 < 1e-9) {
      t0 -= 1;
      t1 += 1;
    }
  }
  double X(double t) const { return kLeft + (t - t0) / (t1 - t0) * (kWidth - kLeft - kRight); }
};

double ModeY(Mode m) {
  return kTop + ModeIndex(m) * kBand + kBand / 2;
}

/// A tick's label: the UTC time of day, with tenths when the span is short.
std::string TickLabel(double t, double span) {
  const std::string iso = UtcIso8601(t);  // 2026-12-25T06:36:27.125Z
  const std::string clock = iso.substr(11, span < 60 ? 10 : 8);
  return span >= 86400 ? iso.substr(0, 10) + " " + clock : clock;
}

/// The x axis with its ticks and the caption; `y` is the axis line.
std::string XAxis(const TimeScale& s, double y, double top) {
  std::string out =
      Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='axis'/>", kLeft, y, kWidth - kRight, y);
  for (int i = 0; i <= kTicks; ++i) {
    const double t = s.t0 + (s.t1 - s.t0) * i / kTicks;
    const double x = s.X(t);
    out += Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='grid'/>", x, top, x, y);
    out += Format("<text x='%.1f' y='%.1f' class='tick' text-anchor='middle'>%s</text>", x, y + 16,
                  HtmlEscape(TickLabel(t, s.t1 - s.t0)).c_str());
  }
  out += Format("<text x='%.1f' y='%.1f' class='caption' text-anchor='middle'>capture time (UTC)</text>",
                (kLeft + kWidth - kRight) / 2, y + 34);
  return out;
}

/// The tooltip of a decision's marks.
std::string Title(const DecisionRecord& r, const std::string& what) {
  return "<title>" +
         HtmlEscape(Format("%s %s: %s (p %.3f)%s", UtcIso8601(r.capture_time).c_str(), r.event_id.c_str(),
                           std::string(ModeName(r.final_mode)).c_str(), r.final_probability,
                           what.empty() ? "" : (", " + what).c_str())) +
         "</title>";
}

std::string Diamond(double x, double y, double s, const char* color) {
  return Format(
      "<path d='M%.1f %.1fL%.1f %.1fL%.1f %.1fL%.1f %.1fZ' fill='none' stroke='%s' stroke-width='2'/>", x,
      y - s, x + s, y, x, y + s, x - s, y, color);
}
std::string Triangle(double x, double y, double s, const char* color) {
  return Format("<path d='M%.1f %.1fL%.1f %.1fL%.1f %.1fZ' fill='none' stroke='%s' stroke-width='2'/>", x,
                y - s, x + s, y + s * 0.8, x - s, y + s * 0.8, color);
}
std::string Ring(double x, double y, double r, const char* color) {
  return Format("<circle cx='%.1f' cy='%.1f' r='%.1f' fill='none' stroke='%s' stroke-width='1.5'/>", x, y, r,
                color);
}
std::string Cross(double x, double y, double s, const char* color) {
  return Format("<path d='M%.1f %.1fL%.1f %.1fM%.1f %.1fL%.1f %.1f' stroke='%s' stroke-width='2'/>", x - s,
                y - s, x + s, y + s, x - s, y + s, x + s, y - s, color);
}
std::string Square(double x, double y, double s, const char* color) {
  return Format("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='%s'/>", x - s, y - s, 2 * s, 2 * s,
                color);
}
std::string Dot(double x, double y, double p) {
  const double q = std::clamp(p, 0.0, 1.0);
  return Format("<circle cx='%.1f' cy='%.1f' r='%.1f' fill='%s' fill-opacity='%.2f'/>", x, y, 2.5 + 4.5 * q,
                kBlue, 0.3 + 0.7 * q);
}

std::string Legend() {
  struct Item {
    std::string mark;
    const char* text;
  };
  const Item items[] = {
      {Dot(8, 0, 0.9), "final mode (size, opacity: probability)"},
      {Diamond(8, 0, 6, kRed), "guard replaced the model's mode (dashed: from it)"},
      {Triangle(8, 0, 6, kOrange), "guard answered the conservative mode"},
      {Ring(8, 0, 7, "#000"), "needs confirmation"},
      {Cross(8, 0, 5, kGrey), "degraded answer"},
      {Square(8, 0, 4, kPurple), "cascade revision (its mode)"},
  };
  // Two rows of three, so the legend fits the chart's width.
  std::string out;
  for (std::size_t i = 0; i < std::size(items); ++i) {
    out += Format("<g transform='translate(%.1f %.1f)'>%s<text x='20' y='4' class='tick'>%s</text></g>",
                  kLeft + static_cast<double>(i % 3) * 320, 14.0 + static_cast<double>(i / 3) * 22,
                  items[i].mark.c_str(), items[i].text);
  }
  out += Format(
      "<text x='%.1f' y='18' class='tick'><tspan class='critical-key'>bold red</tspan>: "
      "safety-critical mode</text>",
      kLeft - 240);
  return out;
}

}  // namespace

std::string Format(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

DecisionFlags FlagsOf(const DecisionRecord& r) {
  DecisionFlags f;
  f.replaced = r.guard == memory::GuardAction::kReplaced;
  f.conservative = r.guard == memory::GuardAction::kConservative;
  f.needs_confirmation = r.needs_confirmation;
  f.degraded = r.degraded;
  f.revised = !r.revisions.empty();
  return f;
}

std::vector<const DecisionRecord*> ChartSample(const std::vector<const DecisionRecord*>& sorted,
                                               std::size_t cap) {
  if (sorted.size() <= cap) return sorted;
  std::vector<bool> keep(sorted.size(), false);
  std::size_t kept = 0;
  std::vector<std::size_t> plain;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (FlagsOf(*sorted[i]).Any() && kept < cap) {
      keep[i] = true;
      ++kept;
    } else if (!FlagsOf(*sorted[i]).Any()) {
      plain.push_back(i);
    }
  }
  const std::size_t room = cap - kept;
  for (std::size_t k = 0; k < room && !plain.empty(); ++k) {
    keep[plain[k * plain.size() / room]] = true;
  }
  std::vector<const DecisionRecord*> out;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (keep[i]) out.push_back(sorted[i]);
  }
  return out;
}

std::string TimelineSvg(const std::vector<const DecisionRecord*>& drawn) {
  const TimeScale s(drawn);
  const double bottom = kTop + kModeCount * kBand;
  std::string out = Format(
      "<svg id='timeline' viewBox='0 0 %.0f %.0f' role='img' aria-label='final mode over capture time'>",
      kWidth, bottom + kAxis);
  out += Legend();
  for (Mode m : kAllModes) {
    const double y = ModeY(m);
    out +=
        Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='grid'/>", kLeft, y, kWidth - kRight, y);
    out += Format("<text x='%.1f' y='%.1f' class='mode%s' text-anchor='end'>%s</text>", kLeft - 8, y + 4,
                  IsSafetyCritical(m) ? " critical" : "", HtmlEscape(ModeName(m)).c_str());
  }
  out += XAxis(s, bottom, kTop);
  // The path of the answers, so a change of mode reads as a step.
  if (drawn.size() > 1) {
    out += "<polyline class='path' points='";
    for (const auto* r : drawn) out += Format("%.1f,%.1f ", s.X(r->capture_time), ModeY(r->final_mode));
    out += "'/>";
  }
  for (const auto* r : drawn) {
    const DecisionFlags f = FlagsOf(*r);
    const double x = s.X(r->capture_time);
    const double y = ModeY(r->final_mode);
    std::string marks = Dot(x, y, r->final_probability);
    std::string what;
    if (f.replaced || f.conservative) {
      // What the model said, joined to what was answered.
      marks += Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='veto'/>", x,
                      ModeY(r->original_mode), x, y);
      marks += f.replaced ? Diamond(x, y, 8, kRed) : Triangle(x, y, 8, kOrange);
      what = std::string("guard ") + (f.replaced ? "replaced " : "conservative instead of ") +
             std::string(ModeName(r->original_mode));
    }
    if (f.needs_confirmation) {
      marks += Ring(x, y, 11, "#000");
      what += what.empty() ? "needs confirmation" : "; needs confirmation";
    }
    if (f.degraded) {
      marks += Cross(x, y - 12, 4, kGrey);
      what += what.empty() ? "degraded" : "; degraded";
    }
    for (const auto& v : r->revisions) {
      marks +=
          Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='revision'/>", x, y, x, ModeY(v.mode));
      marks += Square(x, ModeY(v.mode), 4, kPurple);
      what += (what.empty() ? "revised to " : "; revised to ") + std::string(ModeName(v.mode));
    }
    out += "<g>" + Title(*r, what) + marks + "</g>";
  }
  return out + "</svg>";
}

std::string ProbabilitySvg(const std::vector<const DecisionRecord*>& drawn) {
  constexpr double kTopP = 16;
  constexpr double kHeight = 150;
  const TimeScale s(drawn);
  const double bottom = kTopP + kHeight;
  auto y_of = [&](double p) { return kTopP + (1.0 - std::clamp(p, 0.0, 1.0)) * kHeight; };
  std::string out = Format(
      "<svg id='probability' viewBox='0 0 %.0f %.0f' role='img' aria-label='final probability over capture "
      "time'>",
      kWidth, bottom + kAxis);
  for (double p : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    out += Format("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' class='grid'/>", kLeft, y_of(p),
                  kWidth - kRight, y_of(p));
    out += Format("<text x='%.1f' y='%.1f' class='tick' text-anchor='end'>%.2f</text>", kLeft - 8,
                  y_of(p) + 4, p);
  }
  out += Format("<text x='%.1f' y='%.1f' class='caption' text-anchor='end'>final probability</text>",
                kLeft - 50, kTopP + kHeight / 2 + 4);
  out += XAxis(s, bottom, kTopP);
  if (!drawn.empty()) {
    out += "<polyline class='pline' points='";
    for (const auto* r : drawn) out += Format("%.1f,%.1f ", s.X(r->capture_time), y_of(r->final_probability));
    out += "'/>";
  }
  for (const auto* r : drawn) {
    const bool flagged = FlagsOf(*r).Any();
    out += Format("<circle cx='%.1f' cy='%.1f' r='%s' fill='%s'>%s</circle>", s.X(r->capture_time),
                  y_of(r->final_probability), flagged ? "3.5" : "2", flagged ? kOrange : kBlue,
                  Title(*r, "").c_str());
  }
  return out + "</svg>";
}

}  // namespace locomem::cli::report_detail
