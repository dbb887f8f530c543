#include "locomem/agent/local/calibration.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "locomem/agent/frames.h"
#include "locomem/agent/place_descriptor.h"

namespace locomem::agent::local {
namespace {

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool ParseNumber(std::string_view s, double& out) {
  if (s.empty()) return false;
  std::string tmp(s);
  char* end = nullptr;
  out = std::strtod(tmp.c_str(), &end);
  return end == tmp.c_str() + tmp.size() && std::isfinite(out) && out >= 0.0;
}

}  // namespace

Result<double> ParseClockTime(std::string_view text) {
  double total = 0.0;
  std::size_t start = 0;
  int parts = 0;
  while (true) {
    const std::size_t colon = text.find(':', start);
    const std::string_view part =
        text.substr(start, colon == std::string_view::npos ? std::string_view::npos : colon - start);
    double v = 0.0;
    if (!ParseNumber(part, v) || ++parts > 3) {
      return InvalidArgument("time '" + std::string(text.substr(0, 40)) + "' is not HH:MM:SS.mmm");
    }
    total = total * 60.0 + v;
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  return total;
}

Result<std::vector<LabelledEvent>> LoadLabelledWalk(const std::string& dir) {
  const std::string path = dir + "/data.json";
  if (!std::filesystem::exists(path)) return NotFound("labelled walk has no data.json: " + path);
  LOCOMEM_ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return InvalidArgument(path + " is not valid JSON: " + e.what());
  }
  if (!j.is_array()) return InvalidArgument(path + " must hold a JSON array of events");
  std::vector<LabelledEvent> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    const std::string where = path + " entry " + std::to_string(i);
    if (!e.is_object()) return InvalidArgument(where + " is not an object");
    for (const char* key : {"id", "timestamp_start", "command", "locomotion_mode"}) {
      if (!e.contains(key) || !e[key].is_string())
        return InvalidArgument(where + ": field '" + key + "' missing or not a string");
    }
    LabelledEvent le;
    le.id = e["id"].get<std::string>();
    if (le.id.empty() || le.id.find('/') != std::string::npos || le.id.find("..") != std::string::npos) {
      return InvalidArgument(where + ": id '" + le.id.substr(0, 80) + "' is not a plain file name");
    }
    auto ts = ParseClockTime(e["timestamp_start"].get<std::string>());
    if (!ts.ok()) return ts.status().WithContext(where);
    le.timestamp = *ts;
    le.command = e["command"].get<std::string>();
    if (e.contains("command_type") && e["command_type"].is_string())
      le.command_type = e["command_type"].get<std::string>();
    const auto mode = ModeFromName(e["locomotion_mode"].get<std::string>());
    if (!mode) {
      return InvalidArgument(where + ": locomotion_mode '" +
                             e["locomotion_mode"].get<std::string>().substr(0, 80) +
                             "' is not one of the 12 modes");
    }
    le.mode = *mode;
    le.image_path = dir + "/images/" + le.id + ".jpg";
    out.push_back(std::move(le));
  }
  return out;
}

Result<Event> LoadEvent(const LabelledEvent& e, const std::string& session_id) {
  LOCOMEM_ASSIGN_OR_RETURN(std::string bytes, ReadFile(e.image_path));
  auto frames = DecodeGrid(bytes);
  if (!frames.ok()) return frames.status().WithContext(e.image_path);
  Event ev;
  ev.session_id = session_id;
  ev.event_id = e.id;
  ev.timestamp = e.timestamp;
  ev.command = e.command;
  ev.frames = std::move(frames).value();
  return ev;
}

LtmEvent LabelledLtmEvent(const LabelledEvent& le, std::vector<float> text_embedding,
                          std::vector<float> image_embedding, std::vector<float> frame_set,
                          const Perception& p, const ImportOptions& opts) {
  LtmEvent out;
  out.ns = opts.ns;
  out.text_embedding = std::move(text_embedding);
  out.image_embedding = std::move(image_embedding);
  out.frame_set = std::move(frame_set);
  out.mode = le.mode;
  out.confirmed_mode = le.mode;
  out.scores = p.scores;
  out.scores.confidence = 1.0;  // a label is certain
  out.command = le.command;
  out.summary =
      "Labelled: \"" + le.command.substr(0, 120) + "\" was " + std::string(ModeName(le.mode)) + " (" +
      (p.mode == le.mode ? "the frames agreed" : "local perception said " + std::string(ModeName(p.mode))) +
      ")";
  out.timestamp = le.timestamp;
  out.importance = std::max(0.7, p.scores.importance);
  out.last_reinforced = le.timestamp;
  out.category = IsSafetyCritical(le.mode) ? LtmCategory::kSafetyCritical : LtmCategory::kRoutine;
  out.session_id = opts.session_id;
  return out;
}

Result<ImportReport> ImportLabelledWalk(const std::string& dir, memory::MemoryBackend& memory,
                                        TextEmbedder& text, ImageEmbedder& image, PerceptionBackend& backend,
                                        const ImportOptions& opts) {
  LOCOMEM_ASSIGN_OR_RETURN(std::vector<LabelledEvent> walk, LoadLabelledWalk(dir));
  if (opts.limit && *opts.limit < walk.size()) walk.resize(*opts.limit);
  if (opts.skip) {
    const std::size_t begin = std::min(opts.skip->first, walk.size());
    const std::size_t end = std::min(std::max(opts.skip->second, begin), walk.size());
    walk.erase(walk.begin() + static_cast<std::ptrdiff_t>(begin),
               walk.begin() + static_cast<std::ptrdiff_t>(end));
  }
  ImportReport report;
  std::vector<LtmEvent> batch;
  auto flush = [&]() -> Status {
    if (batch.empty()) return Status::Ok();
    auto ids = memory.AddLtmEvents(batch);
    if (!ids.ok()) return ids.status().WithContext("storing calibration events");
    report.ids.insert(report.ids.end(), ids->begin(), ids->end());
    batch.clear();
    return Status::Ok();
  };
  for (const LabelledEvent& le : walk) {
    auto ev = LoadEvent(le, opts.session_id);
    if (!ev.ok()) return ev.status().WithContext("event " + le.id);
    auto te = text.Embed(le.command);
    if (!te.ok()) return te.status().WithContext("embedding the command of event " + le.id);
    auto ie = image.Embed(ev->frames);
    if (!ie.ok()) return ie.status().WithContext("embedding the frames of event " + le.id);
    auto perceived = backend.Perceive(*ev, PerceptionContext{});
    if (!perceived.ok()) return perceived.status().WithContext("perceiving event " + le.id);
    LtmEvent out = LabelledLtmEvent(le, std::move(te).value(), std::move(ie).value(),
                                    DescribeFrameSet(ev->frames), perceived->perception, opts);
    if (IsSafetyCritical(le.mode)) ++report.safety_critical;
    batch.push_back(std::move(out));
    if (batch.size() >= std::max<std::size_t>(1, opts.batch_size)) LOCOMEM_RETURN_IF_ERROR(flush());
  }
  LOCOMEM_RETURN_IF_ERROR(flush());
  report.imported = report.ids.size();
  return report;
}

}  // namespace locomem::agent::local
