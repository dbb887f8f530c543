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

  /// The cached analysis of these frames at `side`, or else `analyse()`'s,
  /// which is then stored (evicting the oldest when full). The key is
  /// computed once for both steps.
  template <class Analyse>
  VisualFeatures FindOrAnalyse(const std::string& event_id, const Frames& frames, int side,
                               Analyse&& analyse) {
    if (event_id.empty()) return analyse();  // no identity: never share
    Key key = MakeKey(event_id, frames, side);
    if (auto hit = Find(key)) return std::move(*hit);
    VisualFeatures features = analyse();
    Store(std::move(key), features);
    return features;
  }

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
  std::optional<VisualFeatures> Find(const Key& key) const;
  void Store(Key key, const VisualFeatures& features);

  std::size_t capacity_;
  mutable std::mutex mu_;
  std::deque<Entry> entries_;  // oldest first
};

}  // namespace locomem::agent::local
