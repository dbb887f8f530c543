// Internal: the namespaces' fitted fusion models, read from long-term memory
// (MemoryBackend::GetModel) and kept for a short while, so that every
// prediction replica uses the model `locomem memory import` stored, without a
// memory read per event.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "locomem/agent/local/fusion_model.h"
#include "locomem/memory/memory_backend.h"

namespace locomem::agent {

class SiteModelCache {
 public:
  /// A namespace's model is read again once it is older than `refresh`.
  explicit SiteModelCache(std::chrono::milliseconds refresh = std::chrono::seconds(10));

  /// The namespace's stored fusion model; null when none is stored, when it
  /// cannot be parsed (logged), or when memory cannot be read (logged; the
  /// last model read, if any, is kept until memory answers again).
  std::shared_ptr<const local::FusionModel> Get(memory::MemoryBackend& memory, const std::string& ns,
                                                const memory::CallOptions& opts);

 private:
  struct Entry {
    std::shared_ptr<const local::FusionModel> model;
    std::chrono::steady_clock::time_point read_at;
    bool reading = false;  ///< a thread is reading it from memory
  };
  /// At most this many namespaces are remembered (the oldest read goes first).
  static constexpr std::size_t kMaxNamespaces = 1024;

  const std::chrono::milliseconds refresh_;
  std::mutex mu_;
  std::map<std::string, Entry> entries_;
};

}  // namespace locomem::agent
