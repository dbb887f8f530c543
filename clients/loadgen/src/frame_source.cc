#include "locomem/loadgen/frame_source.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <unordered_map>

#include "locomem/synth/synth.h"

namespace locomem::loadgen {
namespace {

Result<std::string> ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open " + path.string());
  std::ostringstream buf;
  buf << in.rdbuf();
  if (!in.good() && !in.eof()) return DataLoss("cannot read " + path.string());
  return buf.str();
}

std::string EncodeGrid(const cv::Mat& grid) {
  std::vector<unsigned char> out;
  cv::imencode(".jpg", grid, out, {cv::IMWRITE_JPEG_QUALITY, 88});
  return {out.begin(), out.end()};
}

}  // namespace

Result<std::vector<FrameItem>> LoadDatasetFrames(const std::filesystem::path& dir, std::size_t max_items) {
  LOCOMEM_ASSIGN_OR_RETURN(const std::string text, ReadFile(dir / "data.json"));
  const nlohmann::json data = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (data.is_discarded() || !data.is_array()) {
    return InvalidArgument((dir / "data.json").string() + " is not a JSON array of events");
  }
  std::vector<FrameItem> items;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (max_items != 0 && items.size() >= max_items) break;
    const nlohmann::json& e = data[i];
    if (!e.is_object() || !e.contains("id") || !e["id"].is_string() || !e.contains("command") ||
        !e["command"].is_string()) {
      return InvalidArgument("event " + std::to_string(i) + " of " + (dir / "data.json").string() +
                             " needs string fields \"id\" and \"command\"");
    }
    const auto image = dir / "images" / (e["id"].get<std::string>() + ".jpg");
    LOCOMEM_ASSIGN_OR_RETURN(std::string grid, ReadFile(image));
    items.push_back({e["command"].get<std::string>(), std::move(grid), e["id"].get<std::string>(), {}});
  }
  if (items.empty()) return InvalidArgument((dir / "data.json").string() + " has no events");
  return items;
}

std::vector<FrameItem> GenerateFrames(std::size_t count, std::uint64_t seed) {
  count = std::max<std::size_t>(count, 1);
  std::vector<FrameItem> items;
  items.reserve(count);
  synth::WalkOptions opts;
  opts.events = static_cast<int>(std::min<std::size_t>(count, 100000));
  opts.seed = seed;
  auto walk = synth::PlanWalk(opts);
  if (walk.ok()) {
    for (const synth::SynthEvent& e : *walk) {
      items.push_back(
          {e.command, EncodeGrid(synth::TileGrid(synth::RenderFrames(e.mode, e.render_seed))), {}, {}});
    }
  }
  return items;
}

Result<std::size_t> AttachAudio(std::vector<FrameItem>& items, const std::filesystem::path& file_or_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> files;
  if (fs::is_directory(file_or_dir, ec)) {
    for (const auto& entry : fs::directory_iterator(file_or_dir, ec)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".wav" || ext == ".opus" || ext == ".ogg"))
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
  } else if (fs::is_regular_file(file_or_dir, ec)) {
    files.push_back(file_or_dir);
  }
  if (files.empty()) return NotFound("no utterance (.wav, .opus, .ogg) at " + file_or_dir.string());
  std::vector<std::string> audio;
  std::unordered_map<std::string, std::size_t> by_stem;
  for (const fs::path& f : files) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string bytes, ReadFile(f));
    by_stem.emplace(f.stem().string(), audio.size());
    audio.push_back(std::move(bytes));
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto named = items[i].id.empty() ? by_stem.end() : by_stem.find(items[i].id);
    items[i].audio = audio[named != by_stem.end() ? named->second : i % audio.size()];
  }
  return audio.size();
}

const char* GeneratorName() {
  return "synth";
}

}  // namespace locomem::loadgen
