// The three command types of a labelled recording (docs/METHOD.md, "The
// task"): what a spoken command says about the situation the frames show.
#pragma once

#include <optional>
#include <string_view>

namespace locomem {

/// Clear: says what the worker will do. Vague: leaves it open. Safety-
/// critical: wrong or dangerous for what the frames show.
enum class CommandType { kClear = 0, kVague = 1, kSafetyCritical = 2 };
inline constexpr int kCommandTypeCount = 3;

/// "Clear", "Vague", "Safety-Critical" (the recording's strings).
std::string_view CommandTypeName(CommandType t);
/// The type of one of those exact strings; nullopt otherwise.
std::optional<CommandType> CommandTypeFromName(std::string_view name);

}  // namespace locomem
