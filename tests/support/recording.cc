#include "support/recording.h"

#include <cstdlib>

namespace locomem::testing {
namespace {

std::string DatasetVariable() {
  const char* v = std::getenv("LOCOMEM_DATASET");
  return v == nullptr ? std::string() : std::string(v);
}

bool HoldsRecording(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "data.json");
}

}  // namespace

std::optional<std::filesystem::path> RecordingDir() {
  const std::string dir = DatasetVariable();
  if (dir.empty() || !HoldsRecording(dir)) return std::nullopt;
  return std::filesystem::path(dir);
}

std::string NoRecordingReason() {
  const std::string dir = DatasetVariable();
  if (dir.empty()) return "LOCOMEM_DATASET is not set (name a recording folder to run this test)";
  return "LOCOMEM_DATASET=" + dir + " holds no data.json";
}

}  // namespace locomem::testing
