// Validation of an event's scalar fields (frames are validated by decoding).
#include "locomem/agent/event.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "text_util.h"

namespace locomem::agent {

Status ValidateIdentifier(std::string_view field, const std::string& value) {
  const std::string name(field);
  if (value.empty()) {
    // The session id names the worker; an empty one would pool workers' memories.
    return InvalidArgument(name + " is required (it is empty)" +
                           (field == "session_id" ? ": name the worker session" : ""));
  }
  if (value.size() > kMaxSessionIdBytes) {
    return InvalidArgument(name + " is " + std::to_string(value.size()) + " bytes, more than " +
                           std::to_string(kMaxSessionIdBytes));
  }
  for (char ch : value) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                    ch == '-' || ch == '_' || ch == '.' || ch == ':' || ch == '@';
    if (!ok) {
      return InvalidArgument(name + " contains a character outside [A-Za-z0-9._:@-] (byte " +
                             std::to_string(static_cast<int>(static_cast<unsigned char>(ch))) + ")");
    }
  }
  return Status::Ok();
}

Status ValidateSessionId(const std::string& session_id) {
  return ValidateIdentifier("session_id", session_id);
}

Status ValidateNamespace(const std::string& ns) {
  return ValidateIdentifier("namespace", ns);
}

Status ValidateEventFields(const std::string& session_id, double timestamp, const std::string& command,
                           bool has_audio) {
  LOCOMEM_RETURN_IF_ERROR(ValidateSessionId(session_id));
  if (!std::isfinite(timestamp)) return InvalidArgument("timestamp is not a finite number");
  if (timestamp < 0) return InvalidArgument("timestamp is negative (" + std::to_string(timestamp) + ")");
  if (command.size() > kMaxCommandBytes) {
    return InvalidArgument("command is " + std::to_string(command.size()) +
                           " bytes, more than the limit of " + std::to_string(kMaxCommandBytes));
  }
  if (const std::size_t bad = text::FirstInvalidUtf8(command); bad != std::string::npos) {
    return InvalidArgument("command is not valid UTF-8 (at byte " + std::to_string(bad) + ")");
  }
  for (char ch : command) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') {
      return InvalidArgument("command contains a control character (byte " +
                             std::to_string(static_cast<int>(u)) + ")");
    }
  }
  if (text::Trim(command).empty() && !has_audio) return InvalidArgument("command is empty");
  return Status::Ok();
}

Status ValidateEventId(const std::string& id) {
  if (id.size() > 128)
    return InvalidArgument("event_id is " + std::to_string(id.size()) + " bytes, more than 128");
  if (text::FirstInvalidUtf8(id) != std::string::npos) return InvalidArgument("event_id is not valid UTF-8");
  for (char ch : id) {
    if (static_cast<unsigned char>(ch) < 0x20)
      return InvalidArgument("event_id contains a control character");
  }
  return Status::Ok();
}

Status ValidateEvent(const Event& event, bool has_audio) {
  LOCOMEM_RETURN_IF_ERROR(ValidateEventFields(event.session_id, event.timestamp, event.command, has_audio));
  return ValidateEventId(event.event_id);
}

double HeardVagueness(double vagueness, const std::optional<HeardCommand>& heard) {
  if (!heard || !heard->is_command) return vagueness;
  return std::max(vagueness, std::clamp(1.0 - heard->confidence, 0.0, 1.0));
}

}  // namespace locomem::agent
