// Writes the synthetic seed corpora of the fuzz targets:
//   locomem_fuzz_seeds <out dir>   ->  <out>/{rest_request,perception_reply,frames}/seed-*
// Everything is generated here (drawn images, hand-written JSON); nothing
// comes from the dataset.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void Write(const fs::path& dir, int& n, const std::string& bytes) {
  std::ofstream(dir / ("seed-" + std::to_string(n++)), std::ios::binary) << bytes;
}

std::string Encode(const cv::Mat& m, const std::string& ext, const std::vector<int>& params = {}) {
  std::vector<unsigned char> buf;
  cv::imencode(ext, m, buf, params);
  return {buf.begin(), buf.end()};
}

cv::Mat Drawn(int w, int h, int type) {
  cv::Mat m(h, w, type, cv::Scalar::all(40));
  cv::rectangle(m, {w / 5, h / 5}, {w / 2, h / 2}, cv::Scalar(200, 120, 30), -1);
  cv::line(m, {0, h - 1}, {w - 1, 0}, cv::Scalar(10, 250, 90), 2);
  return m;
}

std::string Base64(const std::string& bytes) {
  static constexpr char kA[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kA[(n >> s) & 63];
  }
  if (bytes.size() - i == 1) {
    const unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    out += std::string{kA[(n >> 18) & 63], kA[(n >> 12) & 63], '=', '='};
  } else if (bytes.size() - i == 2) {
    const unsigned n =
        (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += std::string{kA[(n >> 18) & 63], kA[(n >> 12) & 63], kA[(n >> 6) & 63], '='};
  }
  return out;
}

void Frames(const fs::path& dir) {
  int n = 0;
  Write(dir, n, Encode(Drawn(48, 48, CV_8UC3), ".jpg", {cv::IMWRITE_JPEG_QUALITY, 80}));
  Write(dir, n, Encode(Drawn(60, 36, CV_8UC3), ".jpg", {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  Write(dir, n, Encode(Drawn(40, 40, CV_8UC1), ".jpg"));
  Write(dir, n, Encode(Drawn(48, 48, CV_8UC3), ".png"));
  Write(dir, n, Encode(Drawn(30, 45, CV_8UC1), ".png", {cv::IMWRITE_PNG_COMPRESSION, 9}));
  cv::Mat rgba = Drawn(36, 36, CV_8UC4);
  Write(dir, n, Encode(rgba, ".png"));
  cv::Mat deep;
  Drawn(33, 33, CV_8UC3).convertTo(deep, CV_16UC3, 256.0);
  Write(dir, n, Encode(deep, ".png"));
}

void Perception(const fs::path& dir) {
  int n = 0;
  const json base = {{"chain_of_thought", "Frames 1-9 show a ladder; the command says up."},
                     {"locomotion_mode", "Vertical Ladder Up Climbing"},
                     {"confidence", 0.82},
                     {"vagueness", 0.1},
                     {"discrepancy", 0.05},
                     {"importance", 0.9},
                     {"environment", "construction"},
                     {"primary_object", "ladder"},
                     {"secondary_objects", {"rail", "helmet"}},
                     {"spatial_relationship", "worker in front of the ladder"},
                     {"short_summary", "Climbing up a vertical ladder."}};
  Write(dir, n, base.dump());
  json probs = base;
  probs["mode_probabilities"] = {0.01, 0.01, 0.01, 0.89, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
  Write(dir, n, probs.dump(2));
  json wrong = base;
  wrong["locomotion_mode"] = "Flying";
  Write(dir, n, wrong.dump());
  json range = base;
  range["confidence"] = 1.5;
  Write(dir, n, range.dump());
  json missing = base;
  missing.erase("short_summary");
  Write(dir, n, missing.dump());
  Write(dir, n, "```json\n" + base.dump() + "\n```");
  Write(dir, n, base.dump().substr(0, 120));
}

void Rest(const fs::path& dir) {
  int n = 0;
  const std::string grid = Base64(Encode(Drawn(48, 48, CV_8UC3), ".jpg"));
  const json predict = {{"session_id", "w-1"}, {"command", "I'm walking forward"}, {"timestamp", 12.5},
                        {"grid", grid},        {"condition", "stm+ltm"},           {"disable_guard", false}};
  Write(dir, n, std::string(1, '\0') + predict.dump());
  json rfc = predict;
  rfc["timestamp"] = "2026-03-01T08:15:30.250+01:00";
  rfc.erase("grid");
  rfc["frames"] = json::array();
  for (int i = 0; i < 9; ++i) rfc["frames"].push_back("data:image/png;base64,iVBORw0KGgo=");
  Write(dir, n, std::string(1, '\0') + rfc.dump());
  Write(
      dir, n,
      std::string(1, '\1') + R"({"event_id":"ev-1","confirmed_mode":"STAIR_ASCENSION","session_id":"w-1"})");
  Write(dir, n, std::string(1, '\1') + R"({"eventId":"ev-2","confirmedMode":"Stair Ascension"})");
  Write(dir, n, std::string(1, '\1') + R"({"event_id":"ev-3","confirmed_mode":9})");
  Write(dir, n, std::string(1, '\2') + "session_id=w-2\ncommand=walk\ntimestamp=3.5\ngrid=\xff\xd8\xff\xe0");
  Write(dir, n,
        std::string(1, '\2') +
            "frame1=a\nframe2=b\nframe3=c\nframe4=d\nframe5=e\nframe6=f\nframe7=g\nframe8=h\n"
            "frame9=i\ncommand=up\ndisable_guard=yes");
  Write(dir, n, std::string(1, '\3') + "data:image/jpeg;base64," + grid.substr(0, 64));
  Write(dir, n, std::string(1, '\3') + "QUJD-_==");
  Write(dir, n, std::string(1, '\4') + "2026-03-01T08:15:30Z");
  Write(dir, n, std::string(1, '\4') + "1700000000.125");
  Write(dir, n, std::string(1, '\5') + "STM_ONLY");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: locomem_fuzz_seeds <out dir>\n";
    return 2;
  }
  const fs::path out(argv[1]);
  for (const char* d : {"rest_request", "perception_reply", "frames"}) fs::create_directories(out / d);
  Rest(out / "rest_request");
  Perception(out / "perception_reply");
  Frames(out / "frames");
  std::cout << "seed corpora written to " << out << "\n";
  return 0;
}
