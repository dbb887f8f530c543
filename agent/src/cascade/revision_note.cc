// Notes of the cascade (see revision_note.h).
#include "cascade/revision_note.h"

#include <cstdio>

namespace locomem::agent::cascade {
namespace {

std::string Fixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string Quoted(Mode m) {
  return "'" + std::string(ModeName(m)) + "'";
}

}  // namespace

std::string AskReason(LlmPolicy policy, const PredictionResult& p) {
  switch (policy) {
    case LlmPolicy::kAlways:
      return "policy 'always'";
    case LlmPolicy::kWhenUnclear:
      return "local clarity " + Fixed2(p.clarity) + " <= threshold " + Fixed2(p.threshold);
    case LlmPolicy::kSafetyModesOnly:
      return "safety-critical mode " + Quoted(p.guard.overridden ? p.guard.original_mode : p.final.mode);
  }
  return "policy";
}

std::string RevisionNote(const Revision& r, const PredictionResult& provisional,
                         const std::string& ask_reason, CommitPolicy commit) {
  if (!r.from_llm) {
    std::string n =
        "no LLM revision (" + std::string(SkipReasonName(r.skip.value_or(SkipReason::kLlmError))) + ")";
    if (!r.error.empty()) n += ": " + r.error;
    return n + "; the local answer " + Quoted(provisional.final.mode) + " is final";
  }
  const PredictionResult& x = r.result;
  std::string n = "LLM (" + x.backend + ", asked because " + ask_reason + ") ";
  if (r.mode_changed) {
    n += "changed the mode from " + Quoted(provisional.final.mode) + " to " + Quoted(x.final.mode);
  } else {
    n += "kept the mode " + Quoted(x.final.mode);
  }
  if (!r.agreed) {
    n += "; the models disagreed (local " + Quoted(provisional.guard.original_mode) + ", LLM " +
         Quoted(x.guard.original_mode) + ")";
  }
  n += "; LLM confidence " + Fixed2(x.final.scores.confidence) + " vs local " +
       Fixed2(provisional.final.scores.confidence);
  if (x.refined) n += ", refined with long-term memory";
  if (!x.final.short_summary.empty()) n += "; LLM summary: " + x.final.short_summary;
  if (x.guard.overridden) n += "; safety guard: " + x.guard.reason;
  if (r.remembered) {
    n += "; memory keeps this revision";
  } else {
    n += commit == CommitPolicy::kBeforeNextEvent
             ? "; memory keeps the provisional answer (the revision came after the session's next event)"
             : "; memory keeps the provisional answer (the revision came after max_revision_age)";
  }
  return n;
}

}  // namespace locomem::agent::cascade
