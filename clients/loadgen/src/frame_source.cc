#include "locomem/loadgen/frame_source.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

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
    items.push_back({e["command"].get<std::string>(), std::move(grid)});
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
      items.push_back({e.command, EncodeGrid(synth::TileGrid(synth::RenderFrames(e.mode, e.render_seed)))});
    }
  }
  return items;
}

const char* GeneratorName() {
  return "synth";
}

}  // namespace locomem::loadgen
