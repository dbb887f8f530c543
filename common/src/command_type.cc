#include "locomem/command_type.h"

namespace locomem {

std::string_view CommandTypeName(CommandType t) {
  switch (t) {
    case CommandType::kClear:
      return "Clear";
    case CommandType::kVague:
      return "Vague";
    case CommandType::kSafetyCritical:
      return "Safety-Critical";
  }
  return "Clear";
}

std::optional<CommandType> CommandTypeFromName(std::string_view name) {
  for (int i = 0; i < kCommandTypeCount; ++i) {
    const auto t = static_cast<CommandType>(i);
    if (CommandTypeName(t) == name) return t;
  }
  return std::nullopt;
}

}  // namespace locomem
