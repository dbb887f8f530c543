// A snapshot of the environment variables, taken once by a binary's entry
// point (main) and handed to the functions that apply overrides. Libraries
// never read the process environment: they get values through their config
// structs, and tests pass a map instead of mutating the process.
#pragma once

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/status.h"

namespace locomem::config {

/// "one of a or b", "one of a, b, or c": the expectation of an enum value.
std::string OneOf(const std::vector<std::string>& labels);

class Environment {
 public:
  Environment() = default;
  explicit Environment(std::map<std::string, std::string, std::less<>> vars) : vars_(std::move(vars)) {}
  /// Tests: Environment({{"LOCOMEM_WORKERS", "5"}}).
  Environment(std::initializer_list<std::pair<const std::string, std::string>> vars)
      : vars_(vars.begin(), vars.end()) {}
  /// Every variable of this process. Call from main() only.
  static Environment FromProcess();

  /// The value when set (possibly empty), else nullopt.
  std::optional<std::string> Get(std::string_view name) const;
  /// The value when set and non-empty, else "".
  std::string NonEmpty(std::string_view name) const;

  // Each Override sets *out from the variable when it is set and non-empty;
  // a value that does not parse is INVALID_ARGUMENT naming the variable:
  // `config: environment variable LOCOMEM_WORKERS must be an integer, got 'x'`.
  Status Override(std::string_view name, std::string* out) const;
  Status Override(std::string_view name, int* out) const;
  Status Override(std::string_view name, double* out) const;
  Status Override(std::string_view name, bool* out) const;
  /// One of the named values (the same names as the YAML key takes).
  template <typename E>
  Status OverrideEnum(std::string_view name, E* out,
                      const std::vector<std::pair<std::string, E>>& names) const {
    const std::string v = NonEmpty(name);
    if (v.empty()) return Status::Ok();
    std::vector<std::string> labels;
    for (const auto& [label, value] : names) {
      if (label == v) {
        *out = value;
        return Status::Ok();
      }
      labels.push_back(label);
    }
    return BadValue(name, OneOf(labels), v);
  }
  /// Seconds, fractions allowed, >= 0.
  Status OverrideSeconds(std::string_view name, std::chrono::milliseconds* out) const;

  /// A secret from NAME, else from the file named by NAME_FILE (trailing
  /// whitespace trimmed). NOT_FOUND when neither is set; errors name the
  /// file, never the content.
  Result<std::string> Secret(std::string_view name) const;

 private:
  static Status BadValue(std::string_view name, std::string_view expected, std::string_view got);
  std::map<std::string, std::string, std::less<>> vars_;
};

/// The content of a secret file, trailing whitespace trimmed. NOT_FOUND /
/// PERMISSION_DENIED when it cannot be read, INVALID_ARGUMENT when empty.
Result<std::string> ReadSecretFile(const std::string& path);

/// Strict whole-string parsers shared by the YAML and environment readers.
std::optional<std::int64_t> ParseInt(std::string_view text);
std::optional<double> ParseDouble(std::string_view text);
/// true/false/yes/no/on/off/1/0 (case-insensitive).
std::optional<bool> ParseBool(std::string_view text);

}  // namespace locomem::config
