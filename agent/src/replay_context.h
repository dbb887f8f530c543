// Internal: the replay context kept beside a decision's inputs
// (memory::DecisionInputs::context, docs/DECISIONS.md "Replay"): how the
// frames were decoded and everything memory answered the run, so that
// Agent::Replay runs the same event through the same pipeline steps
// without reading memory.
//
// The format is JSON with shortest round-trip numbers (doubles read back
// bit for bit). Memories are kept without their embeddings and frame sets:
// retrieval has already used them, and the backends read only the rest.
//
// Thread safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/agent/pipeline.h"
#include "locomem/memory/decision.h"
#include "locomem/status.h"

namespace locomem::agent {

/// Version of the context's format; a context of another version is refused.
inline constexpr int kReplayContextVersion = 1;

struct ReplayContext {
  /// Each frame's byte length when the kept grid is nine frames one after
  /// another; empty for one grid image.
  std::vector<std::int64_t> frame_sizes;
  int frame_working_side = 0;  ///< agent::FrameLimits::working_side of the decode
  /// What memory answered: STM, recalled places, the previous mode and the
  /// cycle count, what was stored, and the refinement's retrieval
  /// (DeferredStore::retrieved). `recorded` is set.
  DeferredStore memory;
};

/// The context of the answer `answered` (its run's store step `d`).
std::string EncodeReplayContext(const DeferredStore& d, const PredictionResult& answered,
                                const memory::DecisionContext& ctx);
/// Parses EncodeReplayContext's output. DATA_LOSS when it is not one.
Result<ReplayContext> DecodeReplayContext(std::string_view text);

}  // namespace locomem::agent
