// Dev tool: prints the local backend's command and visual measurements for
// every event of a dataset directory (data.json + images/<id>.jpg) as TSV,
// for inspecting how the cues separate the modes. Nothing is written to the
// repository; output goes to stdout.
//
//   feature_dump DATASET_DIR > /tmp/features.tsv
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "command_model.h"
#include "visual_features.h"

using namespace locomem::agent::local;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: feature_dump DATASET_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  std::ifstream in(dir + "/data.json");
  if (!in) {
    std::cerr << "cannot open " << dir << "/data.json\n";
    return 1;
  }
  const auto data = nlohmann::json::parse(in);
  std::printf(
      "i\tmode\ttype\tvert\thoriz\texpan\trot\tenergy\tchange\ttracked\trung\thshare\tclutter\tupB\tloB\tmean"
      "B\tupDark\thazUp\t"
      "hazAny\twarm\tvague\tcmdtop\tms\tcommand\n");
  const CommandModel commands;
  int i = 0;
  for (const auto& e : data) {
    const std::string id = e["id"];
    cv::Mat grid = cv::imread(dir + "/images/" + id + ".jpg");
    locomem::agent::Frames fr;
    const int s = grid.cols / 3;
    for (int k = 0; k < 9; ++k) fr.frames[k] = grid(cv::Rect((k % 3) * s, (k / 3) * s, s, s)).clone();
    const auto t0 = std::chrono::steady_clock::now();
    const VisualFeatures f = AnalyseFrames(fr, 96);
    const auto t1 = std::chrono::steady_clock::now();
    const CommandEvidence c = commands.Understand(e["command"].get<std::string>());
    const std::string mode = e["locomotion_mode"];
    std::printf(
        "%d\t%s\t%s\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.2f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%."
        "4f\t%.4f\t%.4f\t%.2f\t%s\t%.2f\t%s\n",
        i, std::string(locomem::ModeAbbreviation(*locomem::ModeFromName(mode))).c_str(),
        e["command_type"].get<std::string>().substr(0, 4).c_str(), f.vertical_motion, f.horizontal_motion,
        f.expansion, f.rotation, f.motion_energy, f.frame_change, f.tracked_fraction, f.rung_periodicity,
        f.horizontal_edge_share, f.lower_clutter, f.upper_brightness, f.lower_brightness, f.mean_brightness,
        f.upper_dark_share, f.hazard_upper, f.hazard_any, f.warm_saturated, c.vagueness,
        DescribeTop(c.probabilities, 2).c_str(), std::chrono::duration<double, std::milli>(t1 - t0).count(),
        e["command"].get<std::string>().c_str());
    ++i;
  }
  return 0;
}
