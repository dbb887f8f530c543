// One caller's share of a group commit (ltm_store_write.cc): the events of
// an Add/AddBatch call, or the access-count / importance writes of a
// reinforcing Query. Lives on the caller's stack while it waits.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "locomem/memory/ltm_store.h"

namespace locomem::memory {

struct LtmStore::WriteRequest {
  // --- Add/AddBatch: mirrored into memory after the commit.
  const std::vector<LtmEvent>* source = nullptr;          // the caller's events (with embeddings)
  std::vector<LtmEvent> events;                           // prepared copies, without embeddings
  std::map<std::string, std::pair<int, int>> namespaces;  // namespaces the call may create
  std::vector<std::int64_t> rows;
  DecisionRecord* decision = nullptr;  // the caller's record, written with the events
  // --- Query reinforcement: already applied in memory (in queue order).
  std::vector<AccessWrite> access;

  Status status;
  bool done = false;
};

}  // namespace locomem::memory
