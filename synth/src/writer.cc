// Writing a planned walk to disk in the reference layout.
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "locomem/synth/synth.h"

namespace locomem::synth {

Result<std::vector<SynthEvent>> WriteDataset(const std::filesystem::path& dir, const WalkOptions& options) {
  LOCOMEM_ASSIGN_OR_RETURN(auto events, PlanWalk(options));
  std::error_code ec;
  std::filesystem::create_directories(dir / "images", ec);
  if (ec) return Internal("cannot create " + (dir / "images").string() + ": " + ec.message());
  nlohmann::json data = nlohmann::json::array();
  const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, 88};
  for (const SynthEvent& e : events) {
    const cv::Mat grid = TileGrid(RenderFrames(e.mode, e.render_seed));
    const auto path = dir / "images" / (e.id + ".jpg");
    if (!cv::imwrite(path.string(), grid, jpeg)) return Internal("cannot write " + path.string());
    data.push_back({{"id", e.id},
                    {"timestamp_start", FormatTimestamp(e.start)},
                    {"timestamp_end", FormatTimestamp(e.end)},
                    {"command", e.command},
                    {"command_type", std::string(CommandTypeName(e.command_type))},
                    {"locomotion_mode", std::string(ModeName(e.mode))}});
  }
  // Temp file and rename, so a reader never sees a half-written data.json.
  const auto tmp = dir / "data.json.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << data.dump(2) << "\n";
    if (!out) return Internal("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, dir / "data.json", ec);
  if (ec) return Internal("cannot rename " + tmp.string() + ": " + ec.message());
  return events;
}

}  // namespace locomem::synth
