#include "locomem/agent/result_json.h"

namespace locomem::agent {
namespace {

using nlohmann::json;

json ScoresJson(const Scores& s) {
  return {{"confidence", s.confidence},
          {"vagueness", s.vagueness},
          {"discrepancy", s.discrepancy},
          {"importance", s.importance}};
}

json HitJson(const LtmHit& h) {
  const LtmEvent& e = h.event;
  json ev = {
      {"id", e.id},
      {"namespace", e.ns},
      {"mode", ModeEnumName(e.mode)},
      {"scores", ScoresJson(e.scores)},
      {"command", e.command},
      {"summary", e.summary},
      {"timestamp", e.timestamp},
      {"importance", e.importance},
      {"lastReinforced", e.last_reinforced},
      {"accessCount", std::to_string(e.access_count)},
      {"category", e.category == LtmCategory::kSafetyCritical ? "SAFETY_CRITICAL" : "ROUTINE"},
      {"confirmedMode", e.confirmed_mode ? ModeEnumName(*e.confirmed_mode) : "LOCOMOTION_MODE_UNSPECIFIED"},
      {"sessionId", e.session_id}};
  return {{"event", ev},
          {"textSimilarity", h.text_similarity},
          {"imageSimilarity", h.image_similarity},
          {"similarity", h.similarity},
          {"penalty", h.penalty},
          {"composite", h.composite}};
}

}  // namespace

std::string ModeEnumName(Mode m) {
  std::string out;
  for (char c : ModeName(m)) {
    if (c == ' ' || c == '-') {
      out += '_';
    } else {
      out += static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
    }
  }
  return out;
}

std::string ConditionEnumName(Condition c) {
  switch (c) {
    case Condition::kNoMem:
      return "NO_MEM";
    case Condition::kStmOnly:
      return "STM_ONLY";
    case Condition::kStmLtm:
      return "STM_LTM";
  }
  return "CONDITION_UNSPECIFIED";
}

json PerceptionToApiJson(const Perception& p) {
  json j = {{"mode", ModeEnumName(p.mode)},
            {"modeName", std::string(ModeName(p.mode))},
            {"chainOfThought", p.chain_of_thought},
            {"scores", ScoresJson(p.scores)},
            {"environment", p.environment},
            {"primaryObject", p.primary_object},
            {"secondaryObjects", p.secondary_objects},
            {"spatialRelationship", p.spatial_relationship},
            {"shortSummary", p.short_summary},
            {"modeProbabilities", p.mode_probabilities},
            {"needsConfirmation", p.needs_confirmation},
            {"confirmationReason", p.confirmation_reason}};
  if (p.conflict) {
    j["conflict"] = {{"commandMode", ModeEnumName(p.conflict->command_mode)},
                     {"commandProbability", p.conflict->command_probability},
                     {"sceneMode", ModeEnumName(p.conflict->scene_mode)},
                     {"sceneProbability", p.conflict->scene_probability}};
  }
  return j;
}

json PredictionResultToJson(const PredictionResult& r) {
  json retrieved = json::array();
  for (const LtmHit& h : r.retrieved) retrieved.push_back(HitJson(h));
  json timings = json::array();
  for (const StageTiming& t : r.timings) timings.push_back({{"stage", t.stage}, {"ms", t.ms}});
  json guard = {{"overridden", r.guard.overridden},
                {"originalMode", ModeEnumName(r.guard.original_mode)},
                {"previousMode", r.guard.previous_mode ? ModeEnumName(*r.guard.previous_mode)
                                                       : std::string("LOCOMOTION_MODE_UNSPECIFIED")},
                {"reason", r.guard.reason},
                {"needsConfirmation", r.guard.needs_confirmation},
                {"kept", r.guard.kept}};
  json out = {{"eventId", r.event_id},
              {"sessionId", r.session_id},
              {"revision", 0},
              {"provisional", false},
              {"perception", PerceptionToApiJson(r.final)},
              {"initial", PerceptionToApiJson(r.initial)},
              {"clarity", r.clarity},
              {"threshold", r.threshold},
              {"refined", r.refined},
              {"retrieved", retrieved},
              {"guard", guard},
              {"backend", r.backend},
              {"fallbackReason", r.fallback_reason},
              {"degraded", r.degraded},
              {"condition", ConditionEnumName(r.condition)},
              {"timings", timings},
              {"llmTokens", std::to_string(r.llm_tokens)},
              {"timestamp", r.timestamp}};
  if (r.heard) {
    out["transcript"] = {{"text", r.heard->transcript},
                         {"confidence", r.heard->confidence},
                         {"recognizer", r.heard->recognizer},
                         {"usedAsCommand", r.heard->is_command},
                         {"audioSeconds", r.heard->audio_seconds},
                         {"decodeMs", r.heard->decode_ms},
                         {"fallbackReason", r.heard->fallback_reason}};
  }
  return out;
}

}  // namespace locomem::agent
