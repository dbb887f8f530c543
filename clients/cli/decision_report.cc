#include "decision_report.h"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "decision_report_chart.h"
#include "locomem/eval/svg.h"
#include "locomem/modes.h"
#include "locomem/text.h"

namespace locomem::cli {
namespace {

using memory::DecisionRecord;
using report_detail::Format;

// No external resource: the page is read offline, often from an incident file share.
constexpr const char* kStyle = R"(
body{font:13px/1.4 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:20px;color:#1a1a1a;background:#fff}
h1{font-size:20px;margin:0 0 8px}h2{font-size:16px;margin:22px 0 6px}
dl.meta{display:grid;grid-template-columns:max-content 1fr;gap:2px 14px;margin:0}
dl.meta dt{font-weight:600;color:#444}dl.meta dd{margin:0}
.ok{color:#1b5e20;font-weight:600}.broken{color:#b71c1c;font-weight:600}
.note{color:#555;font-style:italic}
img.thumb{display:block;width:120px;height:auto;margin:3px 0;border:1px solid #ccc}
svg{width:100%;height:auto;max-width:1400px;display:block}
svg .grid{stroke:#e3e3e3;stroke-width:1}svg .axis{stroke:#777;stroke-width:1}
svg .tick{font-size:11px;fill:#333}svg .caption{font-size:12px;fill:#333}
svg .mode{font-size:12px;fill:#222}svg .mode.critical,svg .critical-key{font-weight:700;fill:#8b0000}
svg .path{fill:none;stroke:#9bb5e0;stroke-width:1}svg .pline{fill:none;stroke:#1f5fbf;stroke-width:1.2}
svg .veto{stroke:#c62828;stroke-width:1.5;stroke-dasharray:3 2}
svg .revision{stroke:#7b1fa2;stroke-width:1.5;stroke-dasharray:2 2}
table{border-collapse:collapse;width:100%;font-size:12px}
th,td{border:1px solid #ddd;padding:3px 5px;vertical-align:top;text-align:left}
th{background:#f0f0f0;position:sticky;top:0}
tr:nth-child(even) td{background:#fafafa}
tr.replaced td{background:#fdecea}tr.conservative td{background:#fff4e0}
.badge{display:inline-block;padding:0 4px;border-radius:3px;font-size:11px;font-weight:600}
.b-replaced{background:#c62828;color:#fff}.b-conservative{background:#e67e00;color:#fff}
.b-confirm{background:#000;color:#fff}.b-degraded{background:#616161;color:#fff}
.b-revised{background:#7b1fa2;color:#fff}
.nw{white-space:nowrap}
code{font:11px ui-monospace,Menlo,Consolas,monospace}
.cmd{max-width:320px;overflow-wrap:anywhere}
#pager{margin:8px 0}#pager button{margin-right:6px}
)";

// Pages the table so thousands of rows stay usable; without the script every
// row is shown. No record data is in the script: it reads the DOM only.
constexpr const char* kScript = R"(
(function(){
  var rows=document.querySelectorAll('tr[data-event-id]');
  var per=parseInt(document.body.getAttribute('data-rows-per-page'),10)||200;
  var pages=Math.max(1,Math.ceil(rows.length/per));
  var pager=document.getElementById('pager');
  var label=document.getElementById('page-label');
  var page=0;
  function show(p){
    page=Math.min(Math.max(p,0),pages-1);
    for(var i=0;i<rows.length;i++){rows[i].hidden=Math.floor(i/per)!==page;}
    label.textContent='page '+(page+1)+' of '+pages+' ('+per+' rows per page)';
  }
  if(pages>1){
    pager.hidden=false;
    document.getElementById('prev').addEventListener('click',function(){show(page-1);});
    document.getElementById('next').addEventListener('click',function(){show(page+1);});
    show(0);
  }
  document.body.setAttribute('data-rendered',String(rows.length));
})();
)";

std::string Esc(std::string_view s) {
  return HtmlEscape(s);
}

std::string Short(const std::string& sha) {
  return sha.size() > 12 ? sha.substr(0, 12) : sha;
}

/// "2025-12-25T06:36:27.125Z" over "1766644587.125".
std::string TimeCell(double t) {
  return "<span class='nw'>" + Esc(UtcIso8601(t)) + "</span>" + Format("<br><code>%.3f</code>", t);
}

/// The time of day ("06:36:27.135Z"), the whole time in its tooltip: the
/// capture cell names the date.
std::string ClockCell(double t) {
  const std::string iso = UtcIso8601(t);
  return "<span class='nw' title='" + Esc(iso) + "'>" + Esc(iso.size() > 11 ? iso.substr(11) : iso) +
         "</span>";
}

std::string ModeCell(Mode m) {
  return Esc(ModeName(m)) + " <code>" + Esc(ModeAbbreviation(m)) + "</code>";
}

std::string Header(const ReportInput& in, const std::vector<const DecisionRecord*>& sorted) {
  std::string out = "<h1>Decision report: session " + Esc(in.session) + "</h1><dl class='meta'>";
  auto row = [&](const char* name, const std::string& html) {
    out += std::string("<dt>") + name + "</dt><dd>" + html + "</dd>";
  };
  row("namespace", Esc(in.ns));
  row("session", Esc(in.session));
  auto bound = [](const std::optional<double>& t, const char* open) {
    return t ? Esc(UtcIso8601(*t)) + Format(" (%.3f s)", *t) : std::string(open);
  };
  row("requested range", "from " + bound(in.from, "the first record") + " to " +
                             bound(in.to, "the last record") + (in.to ? " (exclusive)" : ""));
  if (!sorted.empty()) {
    row("decisions span", Esc(UtcIso8601(sorted.front()->capture_time)) +
                              Format(" (%.3f s)", sorted.front()->capture_time) + " to " +
                              Esc(UtcIso8601(sorted.back()->capture_time)) +
                              Format(" (%.3f s)", sorted.back()->capture_time));
  }
  const auto total = static_cast<long long>(in.records.size()) + static_cast<long long>(in.records_left_out);
  row("decisions", Format("<span id='decision-count'>%lld</span>", total));
  std::size_t replaced = 0;
  std::size_t conservative = 0;
  std::size_t confirm = 0;
  std::size_t degraded = 0;
  std::size_t revised = 0;
  for (const auto* r : sorted) {
    const auto f = report_detail::FlagsOf(*r);
    replaced += f.replaced;
    conservative += f.conservative;
    confirm += f.needs_confirmation;
    degraded += f.degraded;
    revised += f.revised;
  }
  row("flagged", Format("guard replaced %zu, guard conservative %zu, needs confirmation %zu, degraded %zu, "
                        "revised %zu",
                        replaced, conservative, confirm, degraded, revised) +
                     (in.records_left_out > 0 ? " (of the listed records)" : ""));
  const ReportChain& c = in.chain;
  if (c.intact) {
    row("hash chain", Format("<span class='ok' id='chain'>intact</span>: %lld records of namespace ",
                             static_cast<long long>(c.records)) +
                          Esc(in.ns) +
                          Format(" verified, head seq %lld ", static_cast<long long>(c.head_seq)) + "<code>" +
                          Esc(c.head_sha256) + "</code>");
  } else if (c.first_break) {
    row("hash chain", "<span class='broken' id='chain'>BROKEN</span>: " +
                          Format("record seq %lld (event ", static_cast<long long>(c.first_break->seq)) +
                          Esc(c.first_break->event_id) + "): " + Esc(c.first_break->reason) +
                          Format("; %lld records before it verified", static_cast<long long>(c.records)));
  } else {
    row("hash chain", "<span class='broken' id='chain'>not verified</span>");
  }
  row("tool", "locomem " + Esc(in.tool_version));
  return out + "</dl>";
}

std::string InputCell(const DecisionRecord& r, const ReportThumbnail* kept) {
  std::string out = "<code>" + Esc(memory::CommandInputName(r.input)) + "</code> <span class='cmd'>" +
                    Esc(r.command) + "</span>";
  if (!r.transcript.empty()) {
    out += "<br>heard: <span class='cmd'>" + Esc(r.transcript) + "</span>" +
           Format(" (%.2f, ", r.asr_confidence) + Esc(r.recognizer) + ")";
  }
  if (kept != nullptr && kept->altered) {
    out += "<br><span class='badge b-replaced'>kept inputs ALTERED</span>";
  } else if (kept != nullptr && !kept->jpeg.empty()) {
    out += "<br><img class='thumb' src='data:image/jpeg;base64," + text::Base64Encode(kept->jpeg) + "' alt='" +
           Esc(kept->caption) + " of " + Esc(r.event_id) + "' title='" + Esc(kept->caption) + "'>";
  }
  if (!r.grid_sha256.empty()) {
    out += "<br>grid <code title='" + Esc(r.grid_sha256) + "'>" + Esc(Short(r.grid_sha256)) + "</code>";
  }
  if (!r.audio_sha256.empty()) {
    out += "<br>audio <code title='" + Esc(r.audio_sha256) + "'>" + Esc(Short(r.audio_sha256)) + "</code>";
  }
  if (kept == nullptr) return out + "<br><span class='note'>inputs not kept</span>";
  return out + "<br><span class='note'>inputs kept (<code>locomem decisions inputs</code>)</span>";
}

std::string Row(const DecisionRecord& r, const ReportThumbnail* kept) {
  const auto f = report_detail::FlagsOf(r);
  const std::string guard(memory::GuardActionName(r.guard));
  std::string cls = f.replaced ? "replaced" : (f.conservative ? "conservative" : "");
  std::string out = "<tr data-event-id='" + Esc(r.event_id) + "' data-guard='" + Esc(guard) +
                    "' data-needs-confirmation='" + (r.needs_confirmation ? "true" : "false") + "'" +
                    (cls.empty() ? "" : " class='" + cls + "'") + ">";
  auto cell = [&](const std::string& html) { out += "<td>" + html + "</td>"; };
  cell(Format("%lld<br><code title='", static_cast<long long>(r.seq)) + Esc(r.record_sha256) + "'>" +
       Esc(Short(r.record_sha256)) + "</code>");
  cell(Esc(r.event_id));
  cell(TimeCell(r.capture_time));
  cell("recv " + ClockCell(r.received_at) + "<br>ans " + ClockCell(r.answered_at) +
       Format("<br><b>%.1f ms</b>", (r.answered_at - r.received_at) * 1000.0));
  cell(InputCell(r, kept));
  cell(ModeCell(r.final_mode) + Format("<br>p %.3f", r.final_probability));
  cell(ModeCell(r.original_mode) +
       (r.previous_mode ? "<br>prev " + Esc(ModeAbbreviation(*r.previous_mode)) : std::string()));
  std::string guard_html = Esc(guard);
  if (f.replaced) guard_html = "<span class='badge b-replaced'>replaced</span>";
  if (f.conservative) guard_html = "<span class='badge b-conservative'>conservative</span>";
  cell(guard_html);
  cell(r.needs_confirmation ? "<span class='badge b-confirm'>needs confirmation</span>" : "no");
  cell(Esc(memory::DecisionConditionName(r.condition)) + (r.refined ? "<br>refined" : "") +
       (r.degraded ? "<br><span class='badge b-degraded'>degraded</span>" : ""));
  cell(Esc(r.backend) + "<br><code>" + Esc(r.model_id) + "</code>" +
       (r.calibration_model_id.empty() ? "" : "<br><code>" + Esc(r.calibration_model_id) + "</code>"));
  std::string stages;
  for (const auto& t : r.timings) {
    stages += (stages.empty() ? "" : ", ") + std::string("<span class='nw'>") + Esc(t.stage) +
              Format(" %.2f</span>", t.ms);
  }
  cell(stages.empty() ? "-" : stages);
  std::string revisions;
  for (const auto& v : r.revisions) {
    revisions += (revisions.empty() ? "" : "<br>") + std::string("<span class='badge b-revised'>") +
                 Esc(ModeAbbreviation(v.mode)) + "</span>" + Format(" p %.3f at ", v.probability) +
                 Esc(UtcIso8601(v.at)) + " by " + Esc(v.backend);
  }
  cell(revisions.empty() ? "-" : revisions);
  return out + "</tr>\n";
}

constexpr const char* kTableHead =
    "<tr><th>seq / hash</th><th>event</th><th>capture time</th><th>received / answered, latency</th>"
    "<th>input</th><th>final mode</th><th>model's mode</th><th>guard</th><th>confirmation</th>"
    "<th>condition</th><th>backend / model</th><th>stages (ms)</th><th>revisions</th></tr>";

}  // namespace

std::string HtmlEscape(std::string_view text) {
  return eval::svg::Escape(std::string(text));
}

std::string UtcIso8601(double seconds) {
  if (!std::isfinite(seconds)) return "invalid time";
  double whole = std::floor(seconds);
  int ms = static_cast<int>(std::lround((seconds - whole) * 1000.0));
  if (ms == 1000) {
    whole += 1;
    ms = 0;
  }
  const auto t = static_cast<std::time_t>(whole);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "invalid time";
  char buf[40];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  return Format("%s.%03dZ", buf, ms);
}

std::string RenderDecisionReport(const ReportInput& in) {
  std::vector<const DecisionRecord*> sorted;
  sorted.reserve(in.records.size());
  for (const auto& r : in.records) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const DecisionRecord* a, const DecisionRecord* b) {
    return a->capture_time != b->capture_time ? a->capture_time < b->capture_time : a->seq < b->seq;
  });

  std::string out =
      "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
      "<meta http-equiv='Content-Security-Policy' content=\"default-src 'none'; style-src 'unsafe-inline'; "
      "script-src 'unsafe-inline'; img-src data:\">"
      "<title>Decision report: " +
      Esc(in.ns) + " / " + Esc(in.session) + "</title><style>" + kStyle + "</style></head>\n";
  out += Format("<body data-rows='%zu' data-rows-per-page='%zu'>\n", sorted.size(), kReportRowsPerPage);
  out += Header(in, sorted);

  if (sorted.empty()) {
    out += "<p id='no-decisions'><b>No decisions</b> of this session in this range.</p>";
  } else {
    const auto drawn = report_detail::ChartSample(sorted, kReportMaxChartPoints);
    out += "<h2>Final mode over capture time</h2>";
    if (drawn.size() < sorted.size()) {
      out += Format(
          "<p class='note' id='chart-sampled'>The charts show %zu of the %zu listed decisions: every flagged "
          "one and an even sample of the others.</p>",
          drawn.size(), sorted.size());
    }
    out += report_detail::TimelineSvg(drawn);
    out += "<h2>Final probability over capture time</h2>";
    out += report_detail::ProbabilitySvg(drawn);
    out += "<h2>Decisions</h2>";
    if (in.records_left_out > 0) {
      out += Format(
          "<p class='note' id='rows-left-out'>The table lists the first %zu decisions; %lld more match. "
          "Narrow "
          "the range with --from and --to to see them.</p>",
          sorted.size(), static_cast<long long>(in.records_left_out));
    }
    out +=
        "<div id='pager' hidden><button id='prev' type='button'>previous</button><button id='next' "
        "type='button'>next</button><span id='page-label'></span></div>";
    out += "<table><thead>" + std::string(kTableHead) + "</thead><tbody>\n";
    if (in.thumbnails_left_out > 0) {
      out += Format(
          "<p class='note' id='thumbnails-left-out'>%lld more decisions kept their inputs; the page shows "
          "thumbnails for %zu (the flagged ones first).</p>",
          static_cast<long long>(in.thumbnails_left_out), in.thumbnails.size());
    }
    for (const auto* r : sorted) {
      const auto kept = in.thumbnails.find(r->event_id);
      out += Row(*r, kept == in.thumbnails.end() ? nullptr : &kept->second);
    }
    out += "</tbody></table>";
  }
  out += "<script>" + std::string(kScript) + "</script>\n</body></html>\n";
  return out;
}

}  // namespace locomem::cli
