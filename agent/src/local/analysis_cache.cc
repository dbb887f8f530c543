#include "analysis_cache.h"

namespace locomem::agent::local {
namespace {
constexpr std::size_t kSamplesPerFrame = 256;
}  // namespace

AnalysisCache::Key AnalysisCache::MakeKey(const std::string& event_id, const Frames& frames, int side) {
  Key k;
  k.event_id = event_id;
  k.side = side;
  // FNV-1a over 257 bytes sampled evenly across each frame (~2 us for nine):
  // a re-sent event id with other frames (a re-captured view) almost always
  // gets a new key. It is a guard, not a proof: a change confined to a few
  // rows of a full-resolution frame can fall between the samples, and the
  // event id remains the key's main part.
  std::uint64_t h = 1469598103934665603ULL;
  for (const cv::Mat& f : frames.frames) {
    if (f.empty()) continue;
    const std::size_t bytes = f.total() * f.elemSize();
    if (!f.isContinuous() || bytes == 0) continue;
    for (std::size_t i = 0; i <= kSamplesPerFrame; ++i) {
      h ^= f.data[(bytes - 1) * i / kSamplesPerFrame];
      h *= 1099511628211ULL;
    }
  }
  k.pixels = frames.frames[0].empty() ? nullptr : frames.frames[0].data;
  k.checksum = h;
  return k;
}

std::optional<VisualFeatures> AnalysisCache::Find(const Key& key) const {
  std::lock_guard lock(mu_);
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it) {
    if (it->key == key) return it->features;
  }
  return std::nullopt;
}

void AnalysisCache::Store(Key key, const VisualFeatures& features) {
  if (capacity_ == 0) return;
  std::lock_guard lock(mu_);
  if (entries_.size() >= capacity_) entries_.pop_front();
  entries_.push_back(Entry{std::move(key), features});
}

}  // namespace locomem::agent::local
