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

#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::eval {

enum class CommandType { kClear = 0, kVague = 1, kSafetyCritical = 2 };
inline constexpr int kCommandTypeCount = 3;
/// "Clear", "Vague", "Safety-Critical" (the dataset's strings).
std::string_view CommandTypeName(CommandType t);
std::optional<CommandType> CommandTypeFromName(std::string_view name);

struct DatasetEvent {
  std::string id;
  double start = 0.0;  ///< seconds into the recording (capture time of the event)
  double end = 0.0;
  std::string command;
  CommandType command_type = CommandType::kClear;
  Mode true_mode = Mode::kLevelGround;
  std::filesystem::path image_path;  ///< DIR/images/<id>.jpg
  /// The spoken command (AttachAudio); empty: the command text is sent.
  std::filesystem::path audio_path;
};

struct Dataset {
  std::filesystem::path dir;
  std::vector<DatasetEvent> events;  ///< sorted by start time (stable)
};

/// Parses "HH:MM:SS.mmm" (also "MM:SS.mmm" and fractional digits of any
/// length) into seconds. INVALID_ARGUMENT quoting the text otherwise.
Result<double> ParseTimestamp(std::string_view text);

/// Loads and validates DIR/data.json. Every event must have all fields, a
/// known mode and command type, a unique id and an existing image file;
/// errors name the event index and id. NOT_FOUND when data.json is missing.
Result<Dataset> LoadDataset(const std::filesystem::path& dir);

/// Sets every event's audio_path to AUDIO_DIR/<id>.wav (or .opus, .ogg):
/// the recording is then evaluated from its utterances instead of its
/// transcribed commands. NOT_FOUND naming the first event without one.
Status AttachAudio(Dataset& dataset, const std::filesystem::path& audio_dir);

/// Reads a whole file (the grid JPEG). NOT_FOUND / DATA_LOSS with the path.
Result<std::string> ReadFileBytes(const std::filesystem::path& path);

}  // namespace locomem::eval
