#include "locomem/eval/dataset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace locomem::eval {

Result<double> ParseTimestamp(std::string_view text) {
  const auto bad = [&] {
    return InvalidArgument("timestamp '" + std::string(text) + "' is not HH:MM:SS.mmm");
  };
  std::vector<std::string_view> parts;
  std::size_t pos = 0;
  while (true) {
    const std::size_t colon = text.find(':', pos);
    parts.push_back(text.substr(pos, colon == std::string_view::npos ? std::string_view::npos : colon - pos));
    if (colon == std::string_view::npos) break;
    pos = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 3) return bad();
  double seconds = 0.0;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    int v = 0;
    const auto* b = parts[i].data();
    const auto* e = b + parts[i].size();
    if (parts[i].empty() || std::from_chars(b, e, v).ptr != e || v < 0) return bad();
    if (i > 0 && v >= 60) return bad();
    seconds = seconds * 60.0 + v;
  }
  // Seconds with an optional fraction: digits only, so "1e3" is rejected.
  const std::string_view sec = parts.back();
  if (sec.empty() ||
      std::any_of(sec.begin(), sec.end(),
                  [](char c) { return !(std::isdigit(static_cast<unsigned char>(c)) || c == '.'); }) ||
      std::count(sec.begin(), sec.end(), '.') > 1 || sec.front() == '.') {
    return bad();
  }
  const double s = std::stod(std::string(sec));
  if (!(s < 60.0)) return bad();
  return seconds * 60.0 + s;
}

Result<std::string> ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return DataLoss("cannot read " + path.string());
  return ss.str();
}

/// Where a recording's index and frames are: DIR/data.json with DIR/images/,
/// or a clone of the paper's public reference repository as it is
/// (DIR/data/data.json, frames in DIR/data/images/ or DIR/images/).
struct RecordingLayout {
  std::filesystem::path json;
  std::filesystem::path images;
};

Result<RecordingLayout> LocateRecording(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (fs::exists(dir / "data.json")) return RecordingLayout{dir / "data.json", dir / "images"};
  if (fs::exists(dir / "data" / "data.json")) {
    const fs::path beside = dir / "data" / "images";
    return RecordingLayout{dir / "data" / "data.json", fs::is_directory(beside) ? beside : dir / "images"};
  }
  return NotFound("no data.json in " + dir.string() + " (nor in " + (dir / "data").string() +
                  ", the reference repository's layout)");
}

Result<Dataset> LoadDataset(const std::filesystem::path& dir) {
  LOCOMEM_ASSIGN_OR_RETURN(const RecordingLayout layout, LocateRecording(dir));
  const auto& json_path = layout.json;
  LOCOMEM_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(json_path));
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return InvalidArgument(json_path.string() + " is not valid JSON");
  if (!doc.is_array()) return InvalidArgument(json_path.string() + " must hold a JSON array of events");
  Dataset ds;
  ds.dir = dir;
  ds.index = json_path;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const auto& o = doc[i];
    const std::string where = json_path.string() + " event " + std::to_string(i);
    if (!o.is_object()) return InvalidArgument(where + " is not an object");
    for (const char* key :
         {"id", "timestamp_start", "timestamp_end", "command", "command_type", "locomotion_mode"}) {
      if (!o.contains(key) || !o[key].is_string())
        return InvalidArgument(where + ": missing string field '" + key + "'");
    }
    DatasetEvent e;
    e.id = o["id"].get<std::string>();
    const std::string here = where + " (id " + e.id + ")";
    if (e.id.empty() || e.id.find('/') != std::string::npos || e.id.find("..") != std::string::npos) {
      return InvalidArgument(here + ": id must be a non-empty file name");
    }
    if (!ids.insert(e.id).second) return InvalidArgument(here + ": duplicate id");
    auto start = ParseTimestamp(o["timestamp_start"].get<std::string>());
    if (!start.ok()) return start.status().WithContext(here);
    auto end = ParseTimestamp(o["timestamp_end"].get<std::string>());
    if (!end.ok()) return end.status().WithContext(here);
    e.start = *start;
    e.end = *end;
    e.command = o["command"].get<std::string>();
    const auto type = CommandTypeFromName(o["command_type"].get<std::string>());
    if (!type)
      return InvalidArgument(here + ": unknown command_type '" + o["command_type"].get<std::string>() + "'");
    e.command_type = *type;
    const auto mode = ModeFromName(o["locomotion_mode"].get<std::string>());
    if (!mode) {
      return InvalidArgument(here + ": unknown locomotion_mode '" + o["locomotion_mode"].get<std::string>() +
                             "'");
    }
    e.true_mode = *mode;
    e.image_path = layout.images / (e.id + ".jpg");
    if (!std::filesystem::exists(e.image_path))
      return NotFound(here + ": missing image " + e.image_path.string());
    ds.events.push_back(std::move(e));
  }
  std::stable_sort(ds.events.begin(), ds.events.end(),
                   [](const DatasetEvent& a, const DatasetEvent& b) { return a.start < b.start; });
  return ds;
}

Status AttachAudio(Dataset& dataset, const std::filesystem::path& audio_dir) {
  if (!std::filesystem::is_directory(audio_dir))
    return NotFound("audio directory " + audio_dir.string() + " does not exist");
  for (DatasetEvent& e : dataset.events) {
    e.audio_path.clear();
    for (const char* ext : {".wav", ".opus", ".ogg"}) {
      const auto candidate = audio_dir / (e.id + ext);
      if (std::filesystem::exists(candidate)) {
        e.audio_path = candidate;
        break;
      }
    }
    if (e.audio_path.empty())
      return NotFound("no utterance for event " + e.id + " in " + audio_dir.string() + " (expected " + e.id +
                      ".wav, .opus or .ogg)");
  }
  return Status::Ok();
}

}  // namespace locomem::eval
