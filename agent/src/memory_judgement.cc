#include "memory_judgement.h"

#include <algorithm>
#include <array>

namespace locomem::agent {

/// Whether trusted remembered scenes that look like this one mostly name a
/// mode other than `perceived` (PipelineConfig::conflict_min_events).
bool MemoryConflict(const std::vector<LtmHit>& places, Mode perceived, const PipelineConfig& cfg) {
  if (cfg.conflict_min_events <= 0) return false;
  std::array<int, kModeCount> votes{};
  int trusted = 0;
  for (const LtmHit& h : places) {
    const bool trusted_mode = h.event.confirmed_mode || h.event.label_source == LabelSource::kSelfLabelled;
    if (!trusted_mode || h.image_similarity < cfg.conflict_similarity) continue;
    ++votes[static_cast<std::size_t>(ModeIndex(h.event.effective_mode()))];
    ++trusted;
  }
  if (trusted < cfg.conflict_min_events) return false;
  const auto top = std::max_element(votes.begin(), votes.end());
  return 2 * *top > trusted && ModeAt(static_cast<int>(top - votes.begin())) != perceived;
}

/// How far memory may trust the final answer (see PipelineConfig): a guard
/// override is never remembered as what the worker did, and only a clear
/// command that frames and memory agreed with, answered confidently and not
/// refined, labels its own frames.
LabelSource LabelSourceOf(const PredictionResult& r, const Perception& final_p, const PipelineConfig& cfg) {
  if (r.guard.overridden) return LabelSource::kGuardOverride;
  const Scores& s = r.initial.scores;
  const bool clear_and_consistent = r.refine_reason.empty() && s.vagueness <= cfg.self_label_max_vagueness &&
                                    s.discrepancy <= cfg.self_label_max_discrepancy &&
                                    final_p.scores.confidence >= cfg.self_label_min_confidence;
  return clear_and_consistent ? LabelSource::kSelfLabelled : LabelSource::kPrediction;
}

std::optional<PreviousMode> GuardPrevious(bool from_stm, const StmContext& stm,
                                          const std::optional<PreviousMode>& record, double now,
                                          double window_seconds) {
  std::optional<PreviousMode> previous;
  if (from_stm) {
    const StmEntry* newest = nullptr;
    for (const StmEntry& e : stm.entries) {
      if (!newest || e.timestamp > newest->timestamp) newest = &e;
    }
    if (newest) previous = PreviousMode{newest->mode, newest->scores.confidence, newest->timestamp};
  } else {
    previous = record;
  }
  // Same boundary as STM retention: an entry exactly `window` old still counts.
  if (previous && now - previous->timestamp > window_seconds) previous.reset();
  return previous;
}

}  // namespace locomem::agent
