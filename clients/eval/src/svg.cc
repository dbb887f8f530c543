#include "locomem/eval/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace locomem::eval::svg {
namespace {

std::string Num(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Open(int w, int h, const std::string& title) {
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 "
    << w << ' ' << h << "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\">"
    << "<title>" << Escape(title) << "</title>"
    << "<text x=\"" << w / 2 << "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">"
    << Escape(title) << "</text>";
  return o.str();
}

std::string Text(double x, double y, const std::string& s, const std::string& extra = "") {
  return "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" " + extra + ">" + Escape(s) + "</text>";
}

}  // namespace

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string BarChart(const BarChartSpec& spec) {
  const double left = 48, right = 12, top = 28, bottom = 64;
  const double pw = spec.width - left - right;
  const double ph = spec.height - top - bottom;
  double y_max = 1.0;
  if (spec.y_max) {
    y_max = *spec.y_max;
  } else {
    for (const auto& s : spec.series)
      for (const auto& v : s.values)
        if (v) y_max = std::max(y_max, *v);
  }
  if (y_max <= 0) y_max = 1.0;
  std::ostringstream o;
  o << Open(spec.width, spec.height, spec.title);
  // Axes and horizontal grid lines at quarters.
  for (int i = 0; i <= 4; ++i) {
    const double y = top + ph - ph * i / 4.0;
    o << "<line x1=\"" << left << "\" y1=\"" << Num(y) << "\" x2=\"" << left + pw << "\" y2=\"" << Num(y)
      << "\" stroke=\"#ddd\"/>";
    o << Text(left - 4, y + 4, Num(y_max * i / 4.0, spec.value_decimals), "text-anchor=\"end\"");
  }
  o << Text(12, top + ph / 2, spec.y_label,
            "text-anchor=\"middle\" transform=\"rotate(-90 12 " + Num(top + ph / 2) + ")\"");
  const std::size_t nc = std::max<std::size_t>(spec.categories.size(), 1);
  const std::size_t ns = std::max<std::size_t>(spec.series.size(), 1);
  const double group = pw / static_cast<double>(nc);
  const double bar = group * 0.8 / static_cast<double>(ns);
  for (std::size_t c = 0; c < spec.categories.size(); ++c) {
    const double gx = left + group * static_cast<double>(c) + group * 0.1;
    for (std::size_t s = 0; s < spec.series.size(); ++s) {
      const double x = gx + bar * static_cast<double>(s);
      const auto& vals = spec.series[s].values;
      const std::optional<double> v = c < vals.size() ? vals[c] : std::nullopt;
      if (!v) {
        o << Text(x + bar / 2, top + ph - 3, "n/a", "text-anchor=\"middle\" font-size=\"8\" fill=\"#888\"");
        continue;
      }
      const double h = ph * std::clamp(*v / y_max, 0.0, 1.0);
      o << "<rect class=\"bar\" x=\"" << Num(x) << "\" y=\"" << Num(top + ph - h) << "\" width=\""
        << Num(std::max(bar - 1, 1.0)) << "\" height=\"" << Num(h) << "\" fill=\"" << spec.series[s].colour
        << "\"><title>"
        << Escape(spec.series[s].name + " / " + spec.categories[c] + ": " + Num(*v, spec.value_decimals))
        << "</title></rect>";
      if (bar >= 14) {
        o << Text(x + bar / 2, top + ph - h - 2, Num(*v, spec.value_decimals),
                  "text-anchor=\"middle\" font-size=\"8\"");
      }
    }
    o << Text(gx + group * 0.4, top + ph + 14, spec.categories[c], "text-anchor=\"middle\"");
  }
  o << "<line x1=\"" << left << "\" y1=\"" << top + ph << "\" x2=\"" << left + pw << "\" y2=\"" << top + ph
    << "\" stroke=\"#333\"/>";
  // Legend below the axis.
  double lx = left;
  for (const auto& s : spec.series) {
    o << "<rect x=\"" << Num(lx) << "\" y=\"" << Num(spec.height - 22)
      << "\" width=\"10\" height=\"10\" fill=\"" << s.colour << "\"/>"
      << Text(lx + 14, spec.height - 13, s.name);
    lx += 24 + 7.0 * static_cast<double>(s.name.size());
  }
  o << "</svg>";
  return o.str();
}

std::string Heatmap(const HeatmapSpec& spec) {
  const int n_rows = static_cast<int>(spec.row_labels.size());
  const int n_cols = static_cast<int>(spec.col_labels.size());
  const int left = 60, top = 40;
  const int width = left + n_cols * spec.cell + 10;
  const int height = top + n_rows * spec.cell + 40;
  std::ostringstream o;
  o << Open(width, height, spec.title);
  for (int r = 0; r < n_rows; ++r) {
    int row_sum = 0;
    if (r < static_cast<int>(spec.counts.size()))
      for (int v : spec.counts[static_cast<std::size_t>(r)]) row_sum += v;
    o << Text(left - 4, top + r * spec.cell + spec.cell / 2.0 + 4,
              spec.row_labels[static_cast<std::size_t>(r)], "text-anchor=\"end\"");
    for (int c = 0; c < n_cols; ++c) {
      int v = 0;
      if (r < static_cast<int>(spec.counts.size()) &&
          c < static_cast<int>(spec.counts[static_cast<std::size_t>(r)].size()))
        v = spec.counts[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      const double share = row_sum > 0 ? static_cast<double>(v) / row_sum : 0.0;
      // White to dark blue; the diagonal is what a perfect model fills.
      const int red = static_cast<int>(255 - 222 * share);
      const int green = static_cast<int>(255 - 165 * share);
      const int blue = static_cast<int>(255 - 75 * share);
      char fill[16];
      std::snprintf(fill, sizeof fill, "#%02x%02x%02x", red, green, blue);
      const int x = left + c * spec.cell;
      const int y = top + r * spec.cell;
      o << "<rect class=\"cell\" x=\"" << x << "\" y=\"" << y << "\" width=\"" << spec.cell << "\" height=\""
        << spec.cell << "\" fill=\"" << fill << "\" stroke=\"" << (r == c ? "#444" : "#eee") << "\"><title>"
        << Escape(spec.row_labels[static_cast<std::size_t>(r)] + " -> " +
                  spec.col_labels[static_cast<std::size_t>(c)] + ": " + std::to_string(v))
        << "</title></rect>";
      if (v > 0) {
        o << Text(x + spec.cell / 2.0, y + spec.cell / 2.0 + 4, std::to_string(v),
                  std::string("text-anchor=\"middle\" fill=\"") + (share > 0.5 ? "#fff" : "#000") + "\"");
      }
    }
  }
  for (int c = 0; c < n_cols; ++c) {
    const double x = left + c * spec.cell + spec.cell / 2.0;
    const double y = top + n_rows * spec.cell + 12;
    o << Text(x, y, spec.col_labels[static_cast<std::size_t>(c)], "text-anchor=\"middle\" font-size=\"9\"");
  }
  o << Text(left + n_cols * spec.cell / 2.0, height - 6, "predicted", "text-anchor=\"middle\"");
  o << Text(10, top - 8, "true");
  o << "</svg>";
  return o.str();
}

std::string LinePlot(const LinePlotSpec& spec) {
  const double left = 30, right = 10, top = 26, bottom = 40;
  const double pw = spec.width - left - right;
  const double ph = spec.height - top - bottom;
  double y_max = 1e-9;
  for (const auto& c : spec.curves)
    for (double v : c.y) y_max = std::max(y_max, v);
  std::ostringstream o;
  o << Open(spec.width, spec.height, spec.title);
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#999\"/>";
  const double span = spec.x_max - spec.x_min > 0 ? spec.x_max - spec.x_min : 1.0;
  for (int i = 0; i <= 4; ++i) {
    const double x = left + pw * i / 4.0;
    o << Text(x, top + ph + 12, Num(spec.x_min + span * i / 4.0, 2),
              "text-anchor=\"middle\" font-size=\"9\"");
  }
  o << Text(left + pw / 2, spec.height - 16, spec.x_label, "text-anchor=\"middle\"");
  double lx = left;
  for (const auto& c : spec.curves) {
    std::string pts;
    for (std::size_t i = 0; i < c.x.size() && i < c.y.size(); ++i) {
      const double x = left + pw * (c.x[i] - spec.x_min) / span;
      const double y = top + ph - ph * c.y[i] / y_max;
      pts += Num(x) + "," + Num(y) + " ";
    }
    o << "<polyline class=\"kde\" fill=\"none\" stroke=\"" << c.colour << "\" stroke-width=\"2\" points=\""
      << pts << "\"><title>" << Escape(c.name) << "</title></polyline>";
    o << "<rect x=\"" << Num(lx) << "\" y=\"" << spec.height - 10 << "\" width=\"8\" height=\"8\" fill=\""
      << c.colour << "\"/>" << Text(lx + 11, spec.height - 2, c.name, "font-size=\"9\"");
    lx += 20 + 6.0 * static_cast<double>(c.name.size());
  }
  o << "</svg>";
  return o.str();
}

}  // namespace locomem::eval::svg
