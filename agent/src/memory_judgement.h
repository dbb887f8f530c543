// Internal: what memory makes of an answer: whether remembered scenes
// contest it (a reason to refine), which earlier mode the guard judges it
// against, and how far memory may trust it once stored (its label source).
#pragma once

#include <optional>
#include <vector>

#include "locomem/agent/pipeline.h"

namespace locomem::agent {

/// Whether trusted remembered scenes that look like this one mostly name a
/// mode other than `perceived` (PipelineConfig::conflict_min_events).
bool MemoryConflict(const std::vector<LtmHit>& places, Mode perceived, const PipelineConfig& cfg);

/// How far memory may trust the final answer (see PipelineConfig): a guard
/// override is never remembered as what the worker did, and only a clear
/// command that frames and memory agreed with, answered confidently and not
/// refined, labels its own frames.
LabelSource LabelSourceOf(const PredictionResult& r, const Perception& final_p, const PipelineConfig& cfg);

/// The guard's previous mode for an event at `now`: the newest STM entry, or
/// (NoMem, degraded) the session record; none when it is older than the window.
std::optional<PreviousMode> GuardPrevious(bool from_stm, const StmContext& stm,
                                          const std::optional<PreviousMode>& record, double now,
                                          double window_seconds);

}  // namespace locomem::agent
