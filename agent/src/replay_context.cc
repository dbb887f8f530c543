#include "replay_context.h"

#include <nlohmann/json.hpp>

namespace locomem::agent {
namespace {

using nlohmann::json;

json ScoresJson(const Scores& s) {
  return {{"confidence", s.confidence},
          {"vagueness", s.vagueness},
          {"discrepancy", s.discrepancy},
          {"importance", s.importance}};
}

Scores ScoresOf(const json& j) {
  Scores s;
  s.confidence = j.at("confidence").get<double>();
  s.vagueness = j.at("vagueness").get<double>();
  s.discrepancy = j.at("discrepancy").get<double>();
  s.importance = j.at("importance").get<double>();
  return s;
}

json ModeNumber(Mode m) {
  return static_cast<int>(m);
}

Mode ModeOf(const json& j) {
  const int v = j.get<int>();
  if (v < 1 || v > kModeCount) throw std::out_of_range("mode " + std::to_string(v));
  return static_cast<Mode>(v);
}

json HitJson(const LtmHit& h) {
  const LtmEvent& e = h.event;
  return {{"id", e.id},
          {"ns", e.ns},
          {"mode", ModeNumber(e.mode)},
          {"scores", ScoresJson(e.scores)},
          {"command", e.command},
          {"summary", e.summary},
          {"timestamp", e.timestamp},
          {"importance", e.importance},
          {"last_reinforced", e.last_reinforced},
          {"access_count", e.access_count},
          {"category", static_cast<int>(e.category)},
          {"confirmed_mode", e.confirmed_mode ? ModeNumber(*e.confirmed_mode) : json(nullptr)},
          {"session_id", e.session_id},
          {"label_source", static_cast<int>(e.label_source)},
          {"text_similarity", h.text_similarity},
          {"image_similarity", h.image_similarity},
          {"similarity", h.similarity},
          {"penalty", h.penalty},
          {"composite", h.composite}};
}

LtmHit HitOf(const json& j) {
  LtmHit h;
  LtmEvent& e = h.event;
  e.id = j.at("id").get<std::string>();
  e.ns = j.at("ns").get<std::string>();
  e.mode = ModeOf(j.at("mode"));
  e.scores = ScoresOf(j.at("scores"));
  e.command = j.at("command").get<std::string>();
  e.summary = j.at("summary").get<std::string>();
  e.timestamp = j.at("timestamp").get<double>();
  e.importance = j.at("importance").get<double>();
  e.last_reinforced = j.at("last_reinforced").get<double>();
  e.access_count = j.at("access_count").get<std::int64_t>();
  e.category = static_cast<LtmCategory>(j.at("category").get<int>());
  if (!j.at("confirmed_mode").is_null()) e.confirmed_mode = ModeOf(j.at("confirmed_mode"));
  e.session_id = j.at("session_id").get<std::string>();
  e.label_source = static_cast<LabelSource>(j.at("label_source").get<int>());
  h.text_similarity = j.at("text_similarity").get<double>();
  h.image_similarity = j.at("image_similarity").get<double>();
  h.similarity = j.at("similarity").get<double>();
  h.penalty = j.at("penalty").get<double>();
  h.composite = j.at("composite").get<double>();
  return h;
}

json HitsJson(const std::vector<LtmHit>& hits) {
  json out = json::array();
  for (const auto& h : hits) out.push_back(HitJson(h));
  return out;
}

std::vector<LtmHit> HitsOf(const json& j) {
  std::vector<LtmHit> out;
  for (const auto& h : j) out.push_back(HitOf(h));
  return out;
}

json StmJson(const StmContext& stm) {
  json entries = json::array();
  for (const auto& e : stm.entries) {
    entries.push_back({{"event_id", e.event_id},
                       {"timestamp", e.timestamp},
                       {"mode", ModeNumber(e.mode)},
                       {"command", e.command},
                       {"environment", e.environment},
                       {"primary_object", e.primary_object},
                       {"short_summary", e.short_summary},
                       {"scores", ScoresJson(e.scores)}});
  }
  return {{"entries", entries},
          {"lines", stm.lines},
          {"newest_timestamp", stm.newest_timestamp ? json(*stm.newest_timestamp) : json(nullptr)},
          {"session_events", stm.session_events}};
}

StmContext StmOf(const json& j) {
  StmContext stm;
  for (const auto& e : j.at("entries")) {
    StmEntry s;
    s.event_id = e.at("event_id").get<std::string>();
    s.timestamp = e.at("timestamp").get<double>();
    s.mode = ModeOf(e.at("mode"));
    s.command = e.at("command").get<std::string>();
    s.environment = e.at("environment").get<std::string>();
    s.primary_object = e.at("primary_object").get<std::string>();
    s.short_summary = e.at("short_summary").get<std::string>();
    s.scores = ScoresOf(e.at("scores"));
    stm.entries.push_back(std::move(s));
  }
  stm.lines = j.at("lines").get<std::vector<std::string>>();
  if (!j.at("newest_timestamp").is_null()) stm.newest_timestamp = j.at("newest_timestamp").get<double>();
  stm.session_events = j.at("session_events").get<std::int64_t>();
  return stm;
}

}  // namespace

std::string EncodeReplayContext(const DeferredStore& d, const PredictionResult& answered,
                                const memory::DecisionContext& ctx) {
  json previous = nullptr;
  if (d.previous_mode) {
    previous = {{"mode", ModeNumber(d.previous_mode->mode)},
                {"confidence", d.previous_mode->confidence},
                {"timestamp", d.previous_mode->timestamp}};
  }
  // The refinement queried LTM exactly when it names a reason.
  const bool queried = !answered.refine_reason.empty();
  json j = {{"version", kReplayContextVersion},
            {"frame_sizes", ctx.frame_sizes},
            {"frame_working_side", ctx.frame_working_side},
            {"ns", d.ns},
            {"store_stm", d.store_stm},
            {"store_ltm", d.store_ltm},
            {"degraded", d.degraded},
            {"cycles_so_far", d.cycles_so_far},
            {"previous_mode", previous},
            {"stm", StmJson(d.stm)},
            {"place_memories", HitsJson(d.place_memories)},
            {"retrieved", queried ? HitsJson(answered.retrieved) : json(nullptr)}};
  return j.dump();
}

Result<ReplayContext> DecodeReplayContext(std::string_view text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return DataLoss("replay context: not a JSON object");
  ReplayContext out;
  try {
    const int version = j.at("version").get<int>();
    if (version != kReplayContextVersion)
      return DataLoss("replay context: version " + std::to_string(version) + ", this build reads " +
                      std::to_string(kReplayContextVersion));
    out.frame_sizes = j.at("frame_sizes").get<std::vector<std::int64_t>>();
    out.frame_working_side = j.at("frame_working_side").get<int>();
    DeferredStore& d = out.memory;
    d.recorded = true;
    d.ns = j.at("ns").get<std::string>();
    d.store_stm = j.at("store_stm").get<bool>();
    d.store_ltm = j.at("store_ltm").get<bool>();
    d.degraded = j.at("degraded").get<bool>();
    d.cycles_so_far = j.at("cycles_so_far").get<std::int64_t>();
    if (const json& p = j.at("previous_mode"); !p.is_null()) {
      d.previous_mode = PreviousMode{ModeOf(p.at("mode")), p.at("confidence").get<double>(),
                                     p.at("timestamp").get<double>()};
    }
    d.stm = StmOf(j.at("stm"));
    d.place_memories = HitsOf(j.at("place_memories"));
    if (const json& r = j.at("retrieved"); !r.is_null()) d.retrieved = HitsOf(r);
  } catch (const std::exception& e) {
    return DataLoss(std::string("replay context: ") + e.what());
  }
  return out;
}

}  // namespace locomem::agent
