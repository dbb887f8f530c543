#include "locomem/prediction/rest_request.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <vector>

#include "locomem/modes.h"
#include "locomem/prediction/rest_values.h"
#include "locomem/service/result_convert.h"
#include "locomem/text.h"

namespace locomem::prediction {
namespace {

using locomem::text::AsciiLower;

using nlohmann::json;

// Accepted body fields, with their camelCase aliases (protobuf JSON spelling).
const std::map<std::string, std::string>& PredictFieldAliases() {
  static const std::map<std::string, std::string> kAliases = {{"session_id", "session_id"},
                                                              {"sessionId", "session_id"},
                                                              {"event_id", "event_id"},
                                                              {"eventId", "event_id"},
                                                              {"timestamp", "timestamp"},
                                                              {"command", "command"},
                                                              {"grid", "grid"},
                                                              {"frames", "frames"},
                                                              {"condition", "condition"},
                                                              {"backend", "backend"},
                                                              {"namespace", "namespace"},
                                                              {"disable_guard", "disable_guard"},
                                                              {"disableGuard", "disable_guard"},
                                                              {"wait_for_llm", "wait_for_llm"},
                                                              {"waitForLlm", "wait_for_llm"},
                                                              {"true_mode", "true_mode"},
                                                              {"trueMode", "true_mode"},
                                                              {"replay", "replay"},
                                                              {"audio", "audio"}};
  return kAliases;
}

Result<bool> ParseBoolText(std::string_view text, const std::string& field) {
  const std::string v = AsciiLower(text);
  if (v == "true" || v == "1" || v == "yes") return true;
  if (v == "false" || v == "0" || v == "no" || v.empty()) return false;
  return InvalidArgument(field + ": expected true or false, got '" + std::string(text.substr(0, 32)) + "'");
}

// Text fields shared by the JSON and form encodings, after type checks.
struct TextFields {
  std::optional<std::string> session_id, event_id, command, condition, backend, ns, true_mode;
  std::optional<double> timestamp;
  bool disable_guard = false;
  bool wait_for_llm = false;
  bool replay = false;
};

Status Finish(const TextFields& f, const RestDefaults& defaults, v1::PredictRequest& req) {
  if (!f.command && req.audio().empty())
    return InvalidArgument(
        "missing field 'command': send the command as text ('command') or as audio ('audio')");
  if (f.event_id) req.set_event_id(*f.event_id);
  if (f.command) req.set_command(*f.command);
  req.set_timestamp(f.timestamp.value_or(defaults.now));
  if (f.condition && !f.condition->empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(const auto c, ParseConditionName(*f.condition));
    req.set_condition(c);
  }
  if (f.backend) req.set_backend(*f.backend);
  if (f.ns) req.set_namespace_(*f.ns);
  if (f.true_mode) req.set_true_mode(*f.true_mode);
  req.set_disable_guard(f.disable_guard);
  req.set_wait_for_llm(f.wait_for_llm);
  req.set_replay(f.replay);
  if (req.grid().empty() && req.frames_size() == 0)
    return InvalidArgument("missing image: give 'grid' (one 3x3 grid image) or 'frames' (nine frames)");
  if (!req.grid().empty() && req.frames_size() > 0)
    return InvalidArgument("give either 'grid' or 'frames', not both");
  // No shared fallback session: events of different workers must never mix
  // their memory and guard history. An empty id is refused later by the same
  // validation as over gRPC (ValidateSessionId).
  if (!f.session_id)
    return InvalidArgument("missing field 'session_id': session_id is required (one id per worker session)");
  req.set_session_id(*f.session_id);
  return Status::Ok();
}

// Parses a request body. The parser's own explanation (line, column, what it
// expected, e.g. "ill-formed UTF-8 byte") is kept so that the client can fix
// the body. nlohmann's parser is iterative, so deep nesting cannot overflow
// the stack.
Result<json> ParseBody(std::string_view body) {
  // A key given twice in one object would silently take its last value:
  // refuse it (the parser callback sees every key in order).
  std::vector<std::set<std::string>> keys;
  std::optional<std::string> duplicate;
  const json::parser_callback_t track = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == json::parse_event_t::object_end && !keys.empty()) {
      keys.pop_back();
    } else if (event == json::parse_event_t::key && !keys.empty() && !duplicate) {
      const std::string key = parsed.get<std::string>();
      if (!keys.back().insert(key).second) duplicate = key;
    }
    return true;
  };
  try {
    json doc = json::parse(body, track);
    if (duplicate)
      return InvalidArgument("request body gives key '" + duplicate->substr(0, 64) + "' more than once");
    return doc;
  } catch (const json::exception& e) {
    std::string what = e.what();
    // Drop the "[json.exception.parse_error.101] " prefix: it means nothing to a client.
    if (const auto close = what.find("] "); what.starts_with("[json.") && close != std::string::npos)
      what.erase(0, close + 2);
    if (what.size() > 200) what.resize(200);
    return InvalidArgument("request body is not valid JSON: " + what);
  }
}

Result<std::string> RequireString(const json& v, const std::string& field) {
  if (!v.is_string())
    return InvalidArgument(field + ": expected a string, got " + std::string(v.type_name()));
  return v.get<std::string>();
}

}  // namespace

Result<v1::Condition> ParseConditionName(std::string_view text) {
  // CONDITION_UNSPECIFIED is the wire's "not given" (the deployment's
  // condition), not a condition, so it is not in the condition name table.
  if (AsciiLower(text::Trim(text)) == "condition_unspecified") return v1::CONDITION_UNSPECIFIED;
  LOCOMEM_ASSIGN_OR_RETURN(const Condition c, ParseCondition(text));
  return service::ConditionToProto(c);
}

Result<v1::PredictRequest> ParsePredictJson(std::string_view body, const RestDefaults& defaults) {
  LOCOMEM_ASSIGN_OR_RETURN(const json doc, ParseBody(body));
  if (!doc.is_object()) return InvalidArgument("request body must be a JSON object");
  v1::PredictRequest req;
  TextFields f;
  std::set<std::string> seen;
  for (const auto& [key, value] : doc.items()) {
    const auto alias = PredictFieldAliases().find(key);
    if (alias == PredictFieldAliases().end()) return InvalidArgument("unknown field '" + key + "'");
    const std::string& name = alias->second;
    if (!seen.insert(name).second)
      return InvalidArgument("field '" + name + "' is given more than once (as '" + key +
                             "' and another spelling)");
    if (value.is_null()) continue;
    if (name == "timestamp") {
      if (value.is_number()) {
        const double t = value.get<double>();
        if (!std::isfinite(t) || t < 0) return InvalidArgument("timestamp: must be a finite number >= 0");
        f.timestamp = t;
      } else if (value.is_string()) {
        LOCOMEM_ASSIGN_OR_RETURN(f.timestamp, ParseTimestampText(value.get<std::string>(), "timestamp"));
      } else {
        return InvalidArgument("timestamp: expected seconds or an RFC 3339 string, got " +
                               std::string(value.type_name()));
      }
    } else if (name == "grid" || name == "audio") {
      LOCOMEM_ASSIGN_OR_RETURN(const std::string text, RequireString(value, name));
      LOCOMEM_ASSIGN_OR_RETURN(*(name == "grid" ? req.mutable_grid() : req.mutable_audio()),
                               DecodeBase64(text, name));
    } else if (name == "frames") {
      if (!value.is_array()) return InvalidArgument("frames: expected an array of nine base64 strings");
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string field = "frames[" + std::to_string(i) + "]";
        LOCOMEM_ASSIGN_OR_RETURN(const std::string text, RequireString(value[i], field));
        LOCOMEM_ASSIGN_OR_RETURN(*req.add_frames(), DecodeBase64(text, field));
      }
    } else if (name == "disable_guard" || name == "wait_for_llm" || name == "replay") {
      if (!value.is_boolean()) return InvalidArgument(name + ": expected true or false");
      (name == "disable_guard" ? f.disable_guard
       : name == "replay"      ? f.replay
                               : f.wait_for_llm) = value.get<bool>();
    } else {
      LOCOMEM_ASSIGN_OR_RETURN(std::string text, RequireString(value, name));
      if (name == "session_id")
        f.session_id = std::move(text);
      else if (name == "event_id")
        f.event_id = std::move(text);
      else if (name == "command")
        f.command = std::move(text);
      else if (name == "condition")
        f.condition = std::move(text);
      else if (name == "backend")
        f.backend = std::move(text);
      else if (name == "namespace")
        f.ns = std::move(text);
      else if (name == "true_mode")
        f.true_mode = std::move(text);
    }
  }
  LOCOMEM_RETURN_IF_ERROR(Finish(f, defaults, req));
  return req;
}

Result<v1::PredictRequest> ParsePredictForm(const std::vector<FormPart>& parts,
                                            const RestDefaults& defaults) {
  v1::PredictRequest req;
  TextFields f;
  std::array<std::optional<std::string>, 9> numbered;
  std::vector<std::string> repeated;
  std::set<std::string> seen;  // text fields by canonical name
  for (const auto& part : parts) {
    const std::string& n = part.name;
    if (const auto alias = PredictFieldAliases().find(n);
        alias != PredictFieldAliases().end() && alias->second != "grid" && alias->second != "frames" &&
        alias->second != "audio" && !seen.insert(alias->second).second)
      return InvalidArgument("form field '" + alias->second + "' is given more than once");
    if (n == "grid") {
      if (!req.grid().empty()) return InvalidArgument("grid: given more than once");
      if (part.content.empty()) return InvalidArgument("grid: empty file");
      req.set_grid(part.content);
    } else if (n == "audio") {
      if (!req.audio().empty()) return InvalidArgument("audio: given more than once");
      if (part.content.empty()) return InvalidArgument("audio: empty file");
      req.set_audio(part.content);
    } else if (n == "frames" || n == "frames[]") {
      repeated.push_back(part.content);
    } else if (n.size() >= 6 && n.starts_with("frame") && n.size() <= 6 + 1 &&
               std::isdigit(static_cast<unsigned char>(n[5]))) {
      const int index = std::stoi(n.substr(5));
      if (index < 1 || index > 9) return InvalidArgument(n + ": frame parts are named frame1..frame9");
      if (numbered[static_cast<std::size_t>(index - 1)]) return InvalidArgument(n + ": given more than once");
      numbered[static_cast<std::size_t>(index - 1)] = part.content;
    } else if (n == "timestamp") {
      LOCOMEM_ASSIGN_OR_RETURN(f.timestamp, ParseTimestampText(part.content, "timestamp"));
    } else if (n == "disable_guard") {
      LOCOMEM_ASSIGN_OR_RETURN(f.disable_guard, ParseBoolText(part.content, n));
    } else if (n == "wait_for_llm") {
      LOCOMEM_ASSIGN_OR_RETURN(f.wait_for_llm, ParseBoolText(part.content, n));
    } else if (n == "replay") {
      LOCOMEM_ASSIGN_OR_RETURN(f.replay, ParseBoolText(part.content, n));
    } else {
      const auto alias = PredictFieldAliases().find(n);
      if (alias == PredictFieldAliases().end()) return InvalidArgument("unknown form field '" + n + "'");
      const std::string& name = alias->second;
      if (name == "session_id")
        f.session_id = part.content;
      else if (name == "event_id")
        f.event_id = part.content;
      else if (name == "command")
        f.command = part.content;
      else if (name == "condition")
        f.condition = part.content;
      else if (name == "backend")
        f.backend = part.content;
      else if (name == "namespace")
        f.ns = part.content;
      else if (name == "true_mode")
        f.true_mode = part.content;
      else
        return InvalidArgument("form field '" + n + "' is not accepted here");
    }
  }
  const bool any_numbered =
      std::any_of(numbered.begin(), numbered.end(), [](const auto& v) { return v.has_value(); });
  if (any_numbered && !repeated.empty())
    return InvalidArgument("use either frame1..frame9 or repeated 'frames', not both");
  if (any_numbered) {
    for (std::size_t i = 0; i < numbered.size(); ++i) {
      if (!numbered[i])
        return InvalidArgument("frame" + std::to_string(i + 1) + ": missing (nine frames are needed)");
      req.add_frames(*numbered[i]);
    }
  }
  for (auto& r : repeated) req.add_frames(std::move(r));
  LOCOMEM_RETURN_IF_ERROR(Finish(f, defaults, req));
  return req;
}

Result<v1::FeedbackRequest> ParseFeedbackJson(std::string_view body) {
  LOCOMEM_ASSIGN_OR_RETURN(const json doc, ParseBody(body));
  if (!doc.is_object()) return InvalidArgument("request body must be a JSON object");
  v1::FeedbackRequest req;
  std::set<std::string> seen;
  for (const auto& [key, value] : doc.items()) {
    const std::string canonical = key == "eventId"               ? "event_id"
                                  : key == "sessionId"           ? "session_id"
                                  : key.starts_with("confirmed") ? "confirmed_mode"
                                                                 : key;
    if (!seen.insert(canonical).second)
      return InvalidArgument("field '" + canonical + "' is given more than once (as '" + key +
                             "' and another spelling)");
    if (value.is_null()) continue;
    if (key == "event_id" || key == "eventId") {
      LOCOMEM_ASSIGN_OR_RETURN(*req.mutable_event_id(), RequireString(value, "event_id"));
    } else if (key == "session_id" || key == "sessionId") {
      LOCOMEM_ASSIGN_OR_RETURN(*req.mutable_session_id(), RequireString(value, "session_id"));
    } else if (key == "confirmed_mode" || key == "confirmedMode" || key == "confirmed_mode_name" ||
               key == "confirmedModeName") {
      if (value.is_number_integer()) {
        const int v = value.get<int>();
        if (v < 1 || v > kModeCount)
          return InvalidArgument("confirmed_mode: " + std::to_string(v) + " is not a mode (1..12)");
        req.set_confirmed_mode(static_cast<v1::LocomotionMode>(v));
        continue;
      }
      LOCOMEM_ASSIGN_OR_RETURN(const std::string text, RequireString(value, "confirmed_mode"));
      if (auto mode = service::ModeFromSpelling(text)) {
        req.set_confirmed_mode(static_cast<v1::LocomotionMode>(static_cast<int>(*mode)));
      } else {
        return InvalidArgument("confirmed_mode: '" + text.substr(0, 64) +
                               "' is not one of the 12 modes (e.g. STAIR_ASCENSION or \"Stair Ascension\")");
      }
    } else {
      return InvalidArgument("unknown field '" + key + "'");
    }
  }
  if (req.event_id().empty()) return InvalidArgument("missing field 'event_id'");
  if (req.confirmed_mode() == v1::LOCOMOTION_MODE_UNSPECIFIED)
    return InvalidArgument("missing field 'confirmed_mode'");
  return req;
}

}  // namespace locomem::prediction
