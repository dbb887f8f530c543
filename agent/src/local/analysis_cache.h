// Internal: remembers the visual analysis of the last few events so that
// Refine (which re-runs the evidence on the same frames) does not analyse
// the nine frames a second time. Refinement follows Perceive of the same
// event within milliseconds, so a small FIFO is enough.
//
// The key is the event id, the address of the first frame's pixels and a
// checksum of sampled pixels: a hit can only be the very same decoded frames.
// A miss just recomputes, so the output never depends on the cache
// (determinism holds). Thread-safe (one mutex; the critical sections only
// copy a small struct).
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "locomem/agent/frames.h"
#include "visual_features.h"

namespace locomem::agent::local {

class AnalysisCache {
 public:
  explicit AnalysisCache(std::size_t capacity = 64) : capacity_(capacity) {}

  /// The cached analysis of these frames at `side`, if present.
  std::optional<VisualFeatures> Find(const std::string& event_id, const Frames& frames, int side) const;
  /// Stores an analysis (evicting the oldest when full).
  void Store(const std::string& event_id, const Frames& frames, int side, const VisualFeatures& features);

 private:
  struct Key {
    std::string event_id;
    const void* pixels = nullptr;
    std::uint64_t checksum = 0;
    int side = 0;
    bool operator==(const Key&) const = default;
  };
  struct Entry {
    Key key;
    VisualFeatures features;
  };
  static Key MakeKey(const std::string& event_id, const Frames& frames, int side);

  std::size_t capacity_;
  mutable std::mutex mu_;
  std::deque<Entry> entries_;  // oldest first
};

}  // namespace locomem::agent::local
