// The inputs of a decision kept beside its record (decisions.keep_inputs,
// docs/DECISIONS.md): the grid and audio bytes exactly as received, so that
// a reviewer can see what the agent saw and a replay can run it again.
//
// They are not part of the record's body: the body holds their SHA-256
// (grid_sha256, audio_sha256), which the chain protects, so kept bytes that
// were altered no longer match their record. They are pruned after
// `retention_days` and beyond a size cap, oldest first; the record stays.
//
// Thread safety: plain values and pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/memory/decision.h"

namespace locomem::memory {

/// "none" / "safety_critical" / "all" (config values); FromName: nullopt when unknown.
inline std::string_view KeepInputsName(KeepInputs policy) {
  switch (policy) {
    case KeepInputs::kNone:
      return "none";
    case KeepInputs::kSafetyCritical:
      return "safety_critical";
    case KeepInputs::kAll:
      return "all";
  }
  return "none";
}

inline std::optional<KeepInputs> KeepInputsFromName(std::string_view name) {
  for (const KeepInputs p : {KeepInputs::kNone, KeepInputs::kSafetyCritical, KeepInputs::kAll})
    if (name == KeepInputsName(p)) return p;
  return std::nullopt;
}

struct DecisionInputs {
  std::string grid;   ///< the grid image, or the nine frames' bytes one after another; may be empty
  std::string audio;  ///< the audio as received; empty without audio
  /// What a replay needs besides the bytes: how the frames were decoded and
  /// what memory answered the run (the agent's replay context; opaque here).
  /// Its SHA-256 is the record's memory_sha256. Empty for inputs kept
  /// without one.
  std::string context;
  [[nodiscard]] std::int64_t bytes() const {
    return static_cast<std::int64_t>(grid.size() + audio.size() + context.size());
  }
};

/// True when `record`'s outcome falls under `policy`.
inline bool KeepsInputs(KeepInputs policy, const DecisionRecord& r) {
  switch (policy) {
    case KeepInputs::kNone:
      return false;
    case KeepInputs::kAll:
      return true;
    case KeepInputs::kSafetyCritical:
      // What an incident review asks about: a hazardous mode answered or
      // proposed, or an answer the guard changed.
      return IsSafetyCritical(r.final_mode) || IsSafetyCritical(r.original_mode) ||
             r.guard == GuardAction::kReplaced || r.guard == GuardAction::kConservative;
  }
  return false;
}

/// How long kept inputs stay, and how much of them.
struct InputRetention {
  double retention_days = 30;          ///< older inputs are pruned; 0 = no age limit
  std::int64_t max_bytes = 1LL << 30;  ///< beyond it the oldest are pruned; 0 = no size limit
};

/// What one pruning pass removed.
struct InputsPruned {
  std::int64_t by_age = 0;   ///< inputs past retention_days
  std::int64_t by_size = 0;  ///< oldest inputs beyond max_bytes
  std::int64_t bytes = 0;    ///< their total size
  std::int64_t kept = 0;     ///< inputs left
  std::int64_t kept_bytes = 0;
};

}  // namespace locomem::memory
