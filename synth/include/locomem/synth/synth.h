// Synthetic construction-site walks in the reference dataset format.
//
// A walk is a time-ordered list of events, each with a spoken command and a
// 700x700 JPEG grid of nine chronological field-of-view frames rendered with
// OpenCV from simple geometric scenes (floor perspective, ladder rungs, stair
// edges, beams, obstacles). Everything is a pure function of the seed, so the
// same (events, seed) always gives byte-identical output. Nothing here is
// derived from the real dataset.
//
// Thread safety: all functions are reentrant; they share no state.
#pragma once

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "locomem/command_type.h"
#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::synth {

using ::locomem::CommandType;  // locomem/command_type.h
using ::locomem::CommandTypeName;

struct WalkOptions {
  int events = 40;              ///< number of events (>= 1, <= 100000)
  std::uint64_t seed = 1;       ///< everything derives from it
  double start_seconds = 60.0;  ///< recording offset of the first command
};

/// One planned event (before rendering).
struct SynthEvent {
  std::string id;      ///< uuid-shaped, derived from the seed
  double start = 0.0;  ///< command start, seconds into the recording
  double end = 0.0;    ///< command end
  std::string command;
  CommandType command_type = CommandType::kClear;
  Mode mode = Mode::kLevelGround;
  std::uint64_t render_seed = 0;  ///< per-event seed for the renderer
};

/// Plans a plausible walk through a site: level ground between activities,
/// ladders climbed up then down, stairs, low spaces, sitting, obstacles.
/// INVALID_ARGUMENT when `events` is out of range.
Result<std::vector<SynthEvent>> PlanWalk(const WalkOptions& options);

/// Renders the nine 233x233 BGR frames of one event, chronological.
std::vector<cv::Mat> RenderFrames(Mode mode, std::uint64_t seed);
/// Tiles nine frames into one 700x700 grid (row-major; the last pixel row and
/// column, which 3x233 does not cover, are black).
cv::Mat TileGrid(const std::vector<cv::Mat>& frames);

/// "HH:MM:SS.mmm" for a non-negative offset in seconds.
std::string FormatTimestamp(double seconds);

/// Writes `dir/data.json` and `dir/images/<id>.jpg` (creates directories).
/// Returns the planned events. Existing files with the same names are replaced.
Result<std::vector<SynthEvent>> WriteDataset(const std::filesystem::path& dir, const WalkOptions& options);

}  // namespace locomem::synth
