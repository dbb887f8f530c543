#include "locomem/loadgen/frame_source.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#if defined(LOCOMEM_LOADGEN_HAVE_SYNTH)
#include "locomem/synth/synth.h"
#endif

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

#if !defined(LOCOMEM_LOADGEN_HAVE_SYNTH)
// Fallback generator: nine 233x233 frames of a floor in perspective whose
// horizontal edges move down the view over time (a walk forward).
cv::Mat RenderSimpleGrid(std::mt19937_64& rng) {
  constexpr int kSide = 233;
  cv::Mat grid(700, 700, CV_8UC3, cv::Scalar(0, 0, 0));
  std::uniform_int_distribution<int> shade(60, 200);
  const cv::Scalar sky(shade(rng), shade(rng), shade(rng));
  const cv::Scalar floor(shade(rng) / 2, shade(rng) / 2, shade(rng) / 2);
  const int horizon = 70 + static_cast<int>(rng() % 60);
  for (int f = 0; f < 9; ++f) {
    cv::Mat tile = grid(cv::Rect((f % 3) * kSide, (f / 3) * kSide, kSide, kSide));
    tile.setTo(sky);
    cv::rectangle(tile, cv::Rect(0, horizon, kSide, kSide - horizon), floor, cv::FILLED);
    for (int line = 0; line < 6; ++line) {
      const int y = horizon + ((line * 27 + f * 5) % (kSide - horizon));
      cv::line(tile, {0, y}, {kSide - 1, y}, cv::Scalar(230, 230, 230), 2);
    }
  }
  return grid;
}
#endif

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
#if defined(LOCOMEM_LOADGEN_HAVE_SYNTH)
  synth::WalkOptions opts;
  opts.events = static_cast<int>(std::min<std::size_t>(count, 100000));
  opts.seed = seed;
  auto walk = synth::PlanWalk(opts);
  if (walk.ok()) {
    for (const synth::SynthEvent& e : *walk) {
      items.push_back({e.command, EncodeGrid(synth::TileGrid(synth::RenderFrames(e.mode, e.render_seed)))});
    }
    return items;
  }
#endif
#if !defined(LOCOMEM_LOADGEN_HAVE_SYNTH)
  static constexpr std::array<const char*, 6> kCommands = {"I'm walking.",
                                                           "I'm walking forward.",
                                                           "I'm going to step over this pipe.",
                                                           "I'm climbing up the ladder.",
                                                           "I'm going down the stairs.",
                                                           "Let me sit down."};
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < count; ++i) {
    items.push_back({kCommands[i % kCommands.size()], EncodeGrid(RenderSimpleGrid(rng))});
  }
#endif
  return items;
}

const char* GeneratorName() {
#if defined(LOCOMEM_LOADGEN_HAVE_SYNTH)
  return "synth";
#else
  return "opencv";
#endif
}

}  // namespace locomem::loadgen
