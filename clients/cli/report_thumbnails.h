// The thumbnails `locomem decisions report` shows of the inputs kept beside
// decision records (decisions.keep_inputs, docs/DECISIONS.md).
#pragma once

#include <string>

#include "decision_report.h"
#include "locomem/memory/decision.h"
#include "locomem/status.h"

namespace locomem::cli {

/// A small JPEG (`width` pixels wide) of kept grid bytes: the grid image, or
/// the first of nine frames sent one after another; the caption says which.
/// INVALID_ARGUMENT when the bytes do not decode as an image.
Result<ReportThumbnail> MakeThumbnail(const std::string& grid, int width = 240);

/// Fills in.thumbnails from the inputs kept beside in.records: the flagged
/// decisions first, then in capture order, at most kReportMaxThumbnails (the
/// rest counted in thumbnails_left_out). Bytes that no longer match their
/// record's SHA-256 are marked altered; bytes that do not decode get no
/// image. Errors: the log's, other than NOT_FOUND (no inputs kept).
Status ReadThumbnails(memory::DecisionLog& log, ReportInput& in);

}  // namespace locomem::cli
