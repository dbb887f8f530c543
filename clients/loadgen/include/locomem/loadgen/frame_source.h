// The events a load run sends: (command, encoded 3x3 grid) pairs, loaded
// once before the run so that reading files never shows up in latencies;
// optionally a spoken command (encoded audio) sent instead of the text.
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
  std::string grid;   ///< encoded JPEG bytes of the 3x3 grid
  std::string id;     ///< the dataset's event id (empty for generated events)
  std::string audio;  ///< encoded utterance (WAV/Ogg) sent instead of `command`; empty: the text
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

/// Gives every item an utterance read from `file_or_dir`: one file is every
/// event's; a directory's .wav/.opus/.ogg files go to the events in name
/// order, rotating, except that an item whose id names a file
/// (`<id>.wav`, as `locomem-synth --speak-dataset` writes) gets that one.
/// The command text is then not sent. NOT_FOUND when nothing can be read;
/// returns the number of distinct utterances.
Result<std::size_t> AttachAudio(std::vector<FrameItem>& items, const std::filesystem::path& file_or_dir);

/// "synth" or "opencv": which generator GenerateFrames uses in this build.
const char* GeneratorName();

}  // namespace locomem::loadgen
