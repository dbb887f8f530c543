// The one table of backend names (backend_kind.h).
#include "locomem/agent/backend_kind.h"

#include "locomem/config/environment.h"
#include "locomem/config/section.h"

namespace locomem::agent {

const std::vector<std::pair<std::string, BackendKind>>& BackendKindNames() {
  static const std::vector<std::pair<std::string, BackendKind>> kNames = {
      {"local", BackendKind::kLocal},
      {"openai", BackendKind::kOpenAi},
      {"cascade", BackendKind::kCascade},
  };
  return kNames;
}

std::string_view BackendKindName(BackendKind kind) {
  for (const auto& [name, value] : BackendKindNames())
    if (value == kind) return name;
  return "local";  // unreachable: every kind is in the table
}

std::optional<BackendKind> BackendKindFromName(std::string_view name) {
  for (const auto& [label, value] : BackendKindNames())
    if (label == name) return value;
  return std::nullopt;
}

Result<BackendKind> ParseBackendKind(std::string_view name, std::string_view what) {
  if (const auto kind = BackendKindFromName(name)) return *kind;
  std::vector<std::string> labels;
  for (const auto& [label, value] : BackendKindNames()) labels.push_back(label);
  return config::InvalidValue(what, config::OneOf(labels), name);
}

}  // namespace locomem::agent
