// The events a load run sends: (command, encoded 3x3 grid) pairs, loaded
// once before the run so that reading files never shows up in latencies.
//
// Thread safety: the returned vectors are plain values.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "locomem/status.h"

namespace locomem::loadgen {

struct FrameItem {
  std::string command;
  std::string grid;  ///< encoded JPEG bytes of the 3x3 grid
};

/// Reads DIR/data.json (reference format: an array of objects with at least
/// "id" and "command") and DIR/images/<id>.jpg, in file order, at most
/// `max_items` of them (0 = all). NOT_FOUND when data.json or an image is
/// missing; INVALID_ARGUMENT for malformed JSON or an event without id/command.
Result<std::vector<FrameItem>> LoadDatasetFrames(const std::filesystem::path& dir, std::size_t max_items = 0);

/// Generates `count` (>= 1) events in-process: a synthetic walk from
/// locomem_synth when it is linked in, otherwise simple rendered frames
/// (a perspective floor with moving horizontal edges) encoded as 700x700
/// JPEG grids. Deterministic for a given seed.
std::vector<FrameItem> GenerateFrames(std::size_t count, std::uint64_t seed);

/// "synth" or "opencv": which generator GenerateFrames uses in this build.
const char* GeneratorName();

}  // namespace locomem::loadgen
