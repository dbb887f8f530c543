#include "site_model_cache.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace locomem::agent {

SiteModelCache::SiteModelCache(std::chrono::milliseconds refresh) : refresh_(refresh) {}

std::shared_ptr<const local::FusionModel> SiteModelCache::Get(memory::MemoryBackend& memory,
                                                              const std::string& ns,
                                                              const memory::CallOptions& opts) {
  const auto now = std::chrono::steady_clock::now();
  std::shared_ptr<const local::FusionModel> model;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = entries_.find(ns);
    if (it != entries_.end()) {
      // Fresh, or another thread is reading it: the model at hand answers.
      if (now - it->second.read_at < refresh_ || it->second.reading) return it->second.model;
      it->second.reading = true;
      model = it->second.model;
    } else {
      if (entries_.size() >= kMaxNamespaces) {
        entries_.erase(std::min_element(entries_.begin(), entries_.end(), [](const auto& a, const auto& b) {
          return a.second.read_at < b.second.read_at;
        }));
      }
      entries_[ns] = Entry{nullptr, {}, true};
    }
  }
  // The read runs outside the lock: a slow memory never holds up other events.
  auto stored = memory.GetModel(ns, ModelKind::kFusion, opts);
  if (stored.ok()) {
    auto parsed = local::FusionModel::FromJson(stored->body);
    if (parsed.ok()) {
      parsed->id = stored->id;
      model = std::make_shared<const local::FusionModel>(std::move(parsed).value());
    } else {
      spdlog::warn("namespace '{}': stored fusion model {} ignored: {}", ns, stored->id,
                   parsed.status().ToString());
      model = nullptr;
    }
  } else if (stored.status().code() == StatusCode::kNotFound) {
    model = nullptr;
  } else {
    spdlog::warn("namespace '{}': fusion model not read ({}); {}", ns, stored.status().ToString(),
                 model ? "the last one read is kept" : "the cold default answers");
  }
  std::lock_guard<std::mutex> lock(mu_);
  entries_[ns] = Entry{model, now, false};
  return model;
}

}  // namespace locomem::agent
