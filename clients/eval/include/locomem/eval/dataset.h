// Loading a labelled recording in the reference format:
//   DIR/data.json   array of {id, timestamp_start, timestamp_end ("HH:MM:SS.mmm"),
//                   command, command_type (Clear|Vague|Safety-Critical), locomotion_mode}
//   DIR/images/<id>.jpg   700x700 3x3 grid of nine chronological frames
//
// Thread safety: plain values; loading touches only the given directory.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/command_type.h"
#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::eval {

using ::locomem::CommandType;  // locomem/command_type.h
using ::locomem::CommandTypeFromName;
using ::locomem::CommandTypeName;
using ::locomem::kCommandTypeCount;

struct DatasetEvent {
  std::string id;
  double start = 0.0;  ///< seconds into the recording (capture time of the event)
  double end = 0.0;
  std::string command;
  CommandType command_type = CommandType::kClear;
  Mode true_mode = Mode::kLevelGround;
  std::filesystem::path image_path;  ///< <images folder>/<id>.jpg
  /// The spoken command (AttachAudio); empty: the command text is sent.
  std::filesystem::path audio_path;
};

struct Dataset {
  std::filesystem::path dir;    ///< the folder given (a recording, or a clone of the reference repository)
  std::filesystem::path index;  ///< its data.json (DIR/data.json or DIR/data/data.json)
  std::vector<DatasetEvent> events;  ///< sorted by start time (stable)
};

/// Parses "HH:MM:SS.mmm" (also "MM:SS.mmm" and fractional digits of any
/// length) into seconds. INVALID_ARGUMENT quoting the text otherwise.
Result<double> ParseTimestamp(std::string_view text);

/// Loads and validates a recording: DIR/data.json with the frames in
/// DIR/images/, or a clone of the paper's public reference repository as it
/// is (DIR/data/data.json; frames in DIR/data/images/ or DIR/images/).
/// Every event must have all fields, a known mode and command type, a unique
/// id and an existing image file; errors name the event index and id.
/// NOT_FOUND when there is no data.json in either place.
Result<Dataset> LoadDataset(const std::filesystem::path& dir);

/// Sets every event's audio_path to AUDIO_DIR/<id>.wav (or .opus, .ogg):
/// the recording is then evaluated from its utterances instead of its
/// transcribed commands. NOT_FOUND naming the first event without one.
Status AttachAudio(Dataset& dataset, const std::filesystem::path& audio_dir);

/// Reads a whole file (the grid JPEG). NOT_FOUND / DATA_LOSS with the path.
Result<std::string> ReadFileBytes(const std::filesystem::path& path);

}  // namespace locomem::eval
