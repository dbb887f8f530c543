// The --report DIR output: a self-contained report.html (inline CSS and
// SVG, no scripts, no network resources) and a summary.md.
//
// Sections of report.html (element ids, checked by tests): run, ablation
// (measured beside the paper), by-command-type (F1 bars), confusion (heat
// maps per condition), error-rate (by class), per-class, distributions (KDE
// of confidence/vagueness/discrepancy by correctness), refinement (outcome
// chart), safety (guard overrides, unsafe transitions), latency.
#pragma once

#include <filesystem>
#include <string>

#include "locomem/eval/result.h"
#include "locomem/status.h"

namespace locomem::eval {

std::string RenderHtmlReport(const EvalResult& result);
std::string RenderMarkdownSummary(const EvalResult& result);
/// Writes DIR/report.html and DIR/summary.md (creating DIR).
Status WriteReport(const std::filesystem::path& dir, const EvalResult& result);

}  // namespace locomem::eval
