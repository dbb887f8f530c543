// The canonical JSON body of a decision record and its chain hash.
//
// nlohmann::json keeps object keys sorted and prints doubles as the shortest
// string that reads back to the same value, so one record has one body. The
// stored body is what is hashed: verification never re-serialises.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "locomem/digest.h"
#include "locomem/memory/decision_log.h"

namespace locomem::memory {
namespace {

using nlohmann::json;

json ModeJson(Mode m) {
  return std::string(ModeName(m));
}

Result<Mode> ModeOf(const json& j, const char* field) {
  if (!j.is_string()) return DataLoss(std::string("decision record: '") + field + "' is not a mode name");
  auto m = ModeFromName(j.get<std::string>());
  if (!m) return DataLoss(std::string("decision record: '") + field + "' names no mode");
  return *m;
}

template <typename E>
Result<E> EnumOf(const json& j, const char* field, std::optional<E> (*from)(std::string_view)) {
  if (!j.is_string()) return DataLoss(std::string("decision record: '") + field + "' is not a name");
  auto v = from(j.get<std::string>());
  if (!v) return DataLoss(std::string("decision record: '") + field + "' has an unknown value");
  return *v;
}

}  // namespace

std::string CanonicalDecisionBody(const DecisionRecord& r) {
  json evidence = json::object();
  for (const auto& s : r.evidence) evidence[std::string(EvidenceSourceName(s.source))] = s.p;
  json revisions = json::array();
  for (const auto& v : r.revisions) {
    revisions.push_back(
        {{"mode", ModeJson(v.mode)}, {"probability", v.probability}, {"at", v.at}, {"backend", v.backend}});
  }
  json timings = json::array();
  for (const auto& t : r.timings) timings.push_back({{"stage", t.stage}, {"ms", t.ms}});
  json j = {
      {"seq", r.seq},
      {"event_id", r.event_id},
      {"session_id", r.session_id},
      {"namespace", r.ns},
      {"principal", r.principal},
      {"capture_time", r.capture_time},
      {"received_at", r.received_at},
      {"answered_at", r.answered_at},
      {"input",
       {{"kind", CommandInputName(r.input)},
        {"command", r.command},
        {"transcript", r.transcript},
        {"asr_confidence", r.asr_confidence},
        {"recognizer", r.recognizer},
        {"grid_sha256", r.grid_sha256},
        {"audio_sha256", r.audio_sha256}}},
      {"condition", DecisionConditionName(r.condition)},
      {"evidence", evidence},
      {"outcome",
       {{"guard", GuardActionName(r.guard)},
        {"original_mode", ModeJson(r.original_mode)},
        {"previous_mode", r.previous_mode ? ModeJson(*r.previous_mode) : json(nullptr)},
        {"needs_confirmation", r.needs_confirmation},
        {"final_mode", ModeJson(r.final_mode)},
        {"final_probability", r.final_probability},
        {"refined", r.refined},
        {"degraded", r.degraded},
        {"revisions", revisions}}},
      {"timings", timings},
      {"versions",
       {{"config_hash", r.config_hash},
        {"config_version", r.config_version},
        {"backend", r.backend},
        {"model_id", r.model_id},
        {"calibration_model_id", r.calibration_model_id}}},
  };
  // Added with the replay context: absent from records kept without one, so
  // their stored bodies stay what they were.
  if (!r.memory_sha256.empty()) j["input"]["memory_sha256"] = r.memory_sha256;
  return j.dump();
}

Result<DecisionRecord> ParseDecisionBody(std::string_view body) {
  json j = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return DataLoss("decision record: the body is not a JSON object");
  DecisionRecord r;
  try {
    r.seq = j.at("seq").get<std::int64_t>();
    r.event_id = j.at("event_id").get<std::string>();
    r.session_id = j.at("session_id").get<std::string>();
    r.ns = j.at("namespace").get<std::string>();
    r.principal = j.at("principal").get<std::string>();
    r.capture_time = j.at("capture_time").get<double>();
    r.received_at = j.at("received_at").get<double>();
    r.answered_at = j.at("answered_at").get<double>();
    const json& in = j.at("input");
    LOCOMEM_ASSIGN_OR_RETURN(r.input,
                             EnumOf<CommandInput>(in.at("kind"), "input.kind", &CommandInputFromName));
    r.command = in.at("command").get<std::string>();
    r.transcript = in.at("transcript").get<std::string>();
    r.asr_confidence = in.at("asr_confidence").get<double>();
    r.recognizer = in.at("recognizer").get<std::string>();
    r.grid_sha256 = in.at("grid_sha256").get<std::string>();
    r.audio_sha256 = in.at("audio_sha256").get<std::string>();
    r.memory_sha256 = in.value("memory_sha256", std::string());
    LOCOMEM_ASSIGN_OR_RETURN(
        r.condition, EnumOf<DecisionCondition>(j.at("condition"), "condition", &DecisionConditionFromName));
    for (const auto& [name, p] : j.at("evidence").items()) {
      auto source = EvidenceSourceFromName(name);
      if (!source || !p.is_array() || p.size() != kModeCount) {
        return DataLoss("decision record: evidence '" + name +
                        "' is not a known source with 12 probabilities");
      }
      SourceDistribution d;
      d.source = *source;
      for (int i = 0; i < kModeCount; ++i)
        d.p[static_cast<std::size_t>(i)] = p.at(static_cast<std::size_t>(i));
      r.evidence.push_back(d);
    }
    // The body keys them by name; the record lists them in source order.
    std::sort(r.evidence.begin(), r.evidence.end(),
              [](const SourceDistribution& a, const SourceDistribution& b) { return a.source < b.source; });
    const json& out = j.at("outcome");
    LOCOMEM_ASSIGN_OR_RETURN(r.guard,
                             EnumOf<GuardAction>(out.at("guard"), "outcome.guard", &GuardActionFromName));
    LOCOMEM_ASSIGN_OR_RETURN(r.original_mode, ModeOf(out.at("original_mode"), "outcome.original_mode"));
    if (!out.at("previous_mode").is_null()) {
      LOCOMEM_ASSIGN_OR_RETURN(r.previous_mode, ModeOf(out.at("previous_mode"), "outcome.previous_mode"));
    }
    r.needs_confirmation = out.at("needs_confirmation").get<bool>();
    LOCOMEM_ASSIGN_OR_RETURN(r.final_mode, ModeOf(out.at("final_mode"), "outcome.final_mode"));
    r.final_probability = out.at("final_probability").get<double>();
    r.refined = out.at("refined").get<bool>();
    r.degraded = out.at("degraded").get<bool>();
    for (const auto& v : out.at("revisions")) {
      DecisionRevision rev;
      LOCOMEM_ASSIGN_OR_RETURN(rev.mode, ModeOf(v.at("mode"), "outcome.revisions.mode"));
      rev.probability = v.at("probability").get<double>();
      rev.at = v.at("at").get<double>();
      rev.backend = v.at("backend").get<std::string>();
      r.revisions.push_back(std::move(rev));
    }
    for (const auto& t : j.at("timings")) r.timings.push_back({t.at("stage").get<std::string>(), t.at("ms")});
    const json& ver = j.at("versions");
    r.config_hash = ver.at("config_hash").get<std::string>();
    r.config_version = ver.at("config_version").get<std::string>();
    r.backend = ver.at("backend").get<std::string>();
    r.model_id = ver.at("model_id").get<std::string>();
    r.calibration_model_id = ver.at("calibration_model_id").get<std::string>();
  } catch (const json::exception& e) {
    // A body written by CanonicalDecisionBody always has every field: one
    // that does not was written by something else.
    return DataLoss(std::string("decision record: ") + e.what());
  }
  return r;
}

std::string DecisionJsonLine(const DecisionRecord& record) {
  json j = json::parse(CanonicalDecisionBody(record));
  j["prev_sha256"] = record.prev_sha256;
  j["record_sha256"] = record.record_sha256;
  return j.dump();
}

std::string ChainSha256(std::string_view prev_sha256, std::string_view body) {
  std::string data;
  data.reserve(prev_sha256.size() + 1 + body.size());
  data.append(prev_sha256);
  data.push_back('\n');
  data.append(body);
  return Sha256Hex(data);
}

}  // namespace locomem::memory
