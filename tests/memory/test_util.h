// Helpers shared by the memory tests: temp dirs, deterministic vectors, events.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "locomem/types.h"

namespace locomem::memory::testing {

/// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("locomem-memtest-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// A unit vector along axis `i` (mod dim).
inline std::vector<float> Axis(int dim, int i) {
  std::vector<float> v(static_cast<std::size_t>(dim), 0.0F);
  v[static_cast<std::size_t>(i % dim)] = 1.0F;
  return v;
}

/// cos(angle) along axis a, sin(angle) along axis b: cosine with Axis(a) is cos(angle).
inline std::vector<float> Tilted(int dim, int a, int b, double angle) {
  std::vector<float> v(static_cast<std::size_t>(dim), 0.0F);
  v[static_cast<std::size_t>(a)] = static_cast<float>(std::cos(angle));
  v[static_cast<std::size_t>(b)] = static_cast<float>(std::sin(angle));
  return v;
}

inline std::vector<float> RandomVector(std::mt19937& rng, int dim) {
  std::normal_distribution<float> n(0.0F, 1.0F);
  std::vector<float> v(static_cast<std::size_t>(dim));
  for (auto& x : v) x = n(rng);
  return v;
}

inline LtmEvent MakeEvent(const std::string& ns, std::vector<float> text, std::vector<float> image,
                          Mode mode = Mode::kLevelGround, double timestamp = 0.0) {
  LtmEvent e;
  e.ns = ns;
  e.text_embedding = std::move(text);
  e.image_embedding = std::move(image);
  e.mode = mode;
  e.timestamp = timestamp;
  e.scores = {0.8, 0.1, 0.1, 0.7};
  e.command = "I'm walking forward";
  e.summary = "walking on level ground";
  return e;
}

/// A query of namespace `ns` along Axis(dim, axis) in both collections, without reinforcement.
inline LtmQuery QueryAlong(const std::string& ns, int dim, int axis) {
  LtmQuery q;
  q.ns = ns;
  q.text_embedding = Axis(dim, axis);
  q.image_embedding = Axis(dim, axis);
  q.reinforce = false;
  return q;
}

inline StmEntry MakeEntry(double t, Mode mode = Mode::kLevelGround, const std::string& id = "") {
  StmEntry e;
  e.event_id = id.empty() ? "e" + std::to_string(t) : id;
  e.timestamp = t;
  e.mode = mode;
  e.environment = "construction";
  e.primary_object = "ladder";
  return e;
}

}  // namespace locomem::memory::testing
