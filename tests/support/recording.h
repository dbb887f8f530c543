// The optional real recording some tests evaluate on. A user's clone has no
// recording, so these tests skip (with the reason) unless LOCOMEM_DATASET
// names a folder in the reference format (docs/EVALUATION.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace locomem::testing {

/// The folder LOCOMEM_DATASET names, when it holds a recording (DIR/data.json
/// and DIR/images/).
std::optional<std::filesystem::path> RecordingDir();

/// Why RecordingDir() is empty, for GTEST_SKIP().
std::string NoRecordingReason();

}  // namespace locomem::testing
