// The incident timeline of `locomem decisions report` (docs/DECISIONS.md):
// one self-contained HTML page (inline CSS, inline SVG, a small inline
// script; no network resource) from a session's decision records.
//
// RenderDecisionReport is a pure function of its input, so the page can be
// tested without a database; cmd_decisions_report.cc reads the records and
// writes the file.
//
// Thread safety: the functions are pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/memory/decision.h"

namespace locomem::cli {

/// At most this many rows in the page's table; the page names the records left out.
inline constexpr std::size_t kReportMaxRows = 5000;
/// At most this many decisions drawn in the charts: every flagged one (a guard
/// intervention, a confirmation, a degraded answer, a revision) first, then an
/// even sample of the others. The page says when it samples.
inline constexpr std::size_t kReportMaxChartPoints = 2000;
/// Rows per page of the table when the page's script runs (all rows without it).
inline constexpr std::size_t kReportRowsPerPage = 200;

/// What the page shows of the namespace's hash chain (DecisionLog::Verify).
struct ReportChain {
  bool intact = false;
  std::int64_t records = 0;   ///< records verified before the break (all when intact)
  std::int64_t head_seq = 0;  ///< intact: the namespace's newest record
  std::string head_sha256;    ///< intact: its hash
  std::optional<memory::ChainBreak> first_break;
};

/// At most this many decisions show a thumbnail of their kept frames (each
/// is a few KB in the page): the flagged ones first, then in capture order.
inline constexpr std::size_t kReportMaxThumbnails = 300;

/// What a row shows of the inputs kept beside its record.
struct ReportThumbnail {
  std::string jpeg;     ///< a small JPEG of the kept frames; empty when none could be made
  std::string caption;  ///< what it shows ("the 3x3 grid", "frame 1 of 9")
  /// The kept bytes do not match the record's SHA-256 (altered after the answer).
  bool altered = false;
};

/// Everything the page shows.
struct ReportInput {
  std::string ns;
  std::string session;
  std::optional<double> from;  ///< the requested capture-time range (seconds), inclusive
  std::optional<double> to;    ///< exclusive
  ReportChain chain;
  std::string tool_version;
  /// The matching records (at most kReportMaxRows), in any order: the page
  /// sorts them by capture time.
  std::vector<memory::DecisionRecord> records;
  /// Matching records not in `records` (beyond kReportMaxRows).
  std::int64_t records_left_out = 0;
  /// By event id: the decisions whose inputs were kept (decisions.keep_inputs).
  std::map<std::string, ReportThumbnail> thumbnails;
  /// Decisions with kept inputs beyond kReportMaxThumbnails (no thumbnail).
  std::int64_t thumbnails_left_out = 0;
};

/// The page: a complete HTML document. Every text that comes from a record or
/// the input is HTML-escaped.
std::string RenderDecisionReport(const ReportInput& input);

/// `text` with & < > " ' replaced by entities: safe in element content and in
/// quoted attribute values (the evaluation report's eval::svg::Escape).
std::string HtmlEscape(std::string_view text);

/// Seconds since the epoch as UTC ISO-8601 with milliseconds
/// ("2025-12-25T06:36:27.125Z").
std::string UtcIso8601(double seconds);

}  // namespace locomem::cli
