// `locomem decisions --db ltm.db report --session S [--namespace NS] [--from T] [--to T] --out DIR`
// (--namespace also before `report`):
// writes DIR/index.html, the session's incident timeline (decision_report.h),
// read without taking the store's lock.
//
// Exit codes: 0 the page is written (also when no decision matches: the page
// says so); 1 an error (its code name and message on stderr; nothing is
// written); 2 bad usage (--session or --out missing); 3 the page is written
// and the namespace's hash chain is broken (as `verify`).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "decision_report.h"
#include "locomem/memory/decision_log.h"
#include "report_thumbnails.h"

#ifndef LOCOMEM_TOOL_VERSION
#define LOCOMEM_TOOL_VERSION "unknown"
#endif

namespace locomem::cli {
namespace {

constexpr int kUsage = 2;
constexpr int kBrokenChain = 3;
constexpr int kPageSize = 1000;

struct ReportFlags {
  std::string session;
  std::string ns;  ///< after `report`; empty: the one given to `decisions`, else "default"
  std::optional<double> from;
  std::optional<double> to;
  std::string out;
};

int Fail(const Status& s) {
  std::fprintf(stderr, "locomem decisions report: %s\n", s.ToString().c_str());
  return 1;
}

/// The chain of `ns` as the page shows it.
Result<ReportChain> VerifyChain(memory::DecisionLog& log, const std::string& ns) {
  LOCOMEM_ASSIGN_OR_RETURN(memory::ChainReport report, log.Verify(ns));
  ReportChain c;
  c.records = report.records;
  c.first_break = report.first_break;
  c.intact = !report.first_break.has_value();
  for (const auto& h : report.heads) {
    if (h.ns == ns) {
      c.head_seq = h.seq;
      c.head_sha256 = h.record_sha256;
    }
  }
  return c;
}

/// The matching records, at most kReportMaxRows kept; the others only counted,
/// so a long session does not hold every record in memory.
Status ReadRecords(memory::DecisionLog& log, const ReportFlags& f, ReportInput& in) {
  memory::DecisionQuery q;
  q.ns = in.ns;
  q.session_id = f.session;
  q.from = f.from;
  q.to = f.to;
  q.limit = kPageSize;
  while (true) {
    LOCOMEM_ASSIGN_OR_RETURN(memory::DecisionPage page, log.List(q));
    for (auto& r : page.records) {
      if (in.records.size() < kReportMaxRows) {
        in.records.push_back(std::move(r));
      } else {
        ++in.records_left_out;
      }
    }
    if (page.next_seq == 0) return Status::Ok();
    q.after_seq = page.next_seq;
  }
}

/// Writes `html` to DIR/index.html through a temporary file and a rename, so a
/// reader never sees half a page. Creates DIR when it does not exist.
Result<std::string> WritePage(const std::string& dir, const std::string& html) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    return FailedPrecondition("--out " + dir + " exists and is not a directory");
  }
  if (!fs::exists(st) && !fs::create_directories(dir, ec) && ec) {
    return PermissionDenied("cannot create --out directory " + dir + ": " + ec.message());
  }
  const std::string path = (fs::path(dir) / "index.html").string();
  const std::string tmp = path + ".tmp";
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (file == nullptr) {
    return PermissionDenied("cannot write " + tmp + ": " + std::strerror(errno));
  }
  const bool written = std::fwrite(html.data(), 1, html.size(), file) == html.size();
  const int write_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    std::remove(tmp.c_str());
    return Internal("cannot write " + tmp + ": " + std::strerror(written ? errno : write_errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    return Internal("cannot rename " + tmp + " to " + path + ": " + reason);
  }
  return path;
}

int RunReport(const DecisionsOptions& o, const ReportFlags& f) {
  // Checked here rather than with CLI11's required(), whose error exits 106:
  // a missing flag is a usage error, exit 2.
  if (f.session.empty() || f.out.empty()) {
    std::fprintf(
        stderr,
        "locomem decisions report: %s is required\n"
        "usage: locomem decisions --db LTM.db report --session S [--namespace NS] [--from T] [--to T] "
        "--out DIR\n",
        f.session.empty() ? "--session S" : "--out DIR");
    return kUsage;
  }
  auto log = OpenDecisionLog(o);
  if (!log.ok()) return Fail(log.status());

  ReportInput in;
  in.ns = !f.ns.empty() ? f.ns : (o.ns.empty() ? "default" : o.ns);
  in.session = f.session;
  in.from = f.from;
  in.to = f.to;
  in.tool_version = LOCOMEM_TOOL_VERSION;
  auto chain = VerifyChain(**log, in.ns);
  if (!chain.ok()) return Fail(chain.status());
  in.chain = *chain;
  if (Status s = ReadRecords(**log, f, in); !s.ok()) return Fail(s);
  if (Status s = ReadThumbnails(**log, in); !s.ok()) return Fail(s);

  auto path = WritePage(f.out, RenderDecisionReport(in));
  if (!path.ok()) return Fail(path.status());
  const long long total = static_cast<long long>(in.records.size()) + in.records_left_out;
  std::printf("%s: %lld decisions%s; hash chain %s\n", path->c_str(), total,
              total == 0 ? " (the page says no decisions)" : "", in.chain.intact ? "intact" : "BROKEN");
  return in.chain.intact ? 0 : kBrokenChain;
}

}  // namespace

void AddDecisionsReportCommand(CLI::App& decisions_app, std::shared_ptr<const DecisionsOptions> options,
                               int& exit_code) {
  auto flags = std::make_shared<ReportFlags>();
  CLI::App* report = decisions_app.add_subcommand(
      "report", "A session's incident timeline as one self-contained HTML page (DIR/index.html)");
  report->add_option("--session", flags->session, "the worker session (required)");
  report->add_option("--namespace", flags->ns,
                     "LTM namespace (default: that of `decisions`, else \"default\")");
  report->add_option("--from", flags->from, "capture time (seconds), inclusive");
  report->add_option("--to", flags->to, "capture time (seconds), exclusive");
  report->add_option("--out", flags->out,
                     "directory to write index.html into; created when missing (required)");
  report->callback([options, flags, &exit_code] { exit_code = RunReport(*options, *flags); });
}

}  // namespace locomem::cli
