// Helpers for typed service configuration: YAML files whose unknown keys are
// rejected, environment overrides, and strict scalar parsing. yaml-cpp
// throws; these helpers catch and return Status, so config loading never
// throws across a boundary.
//
// Typical loader (one per binary):
//   LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, LoadYamlFile(path));
//   LOCOMEM_RETURN_IF_ERROR(CheckKeys(root, {"listen", "db"}, path));
//   LOCOMEM_RETURN_IF_ERROR(ReadString(root, "listen", &cfg.listen, path));
//   LOCOMEM_RETURN_IF_ERROR(OverrideFromEnv("LOCOMEM_MEMORY_LISTEN", &cfg.listen));
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem::service {

/// Parses a YAML file. NOT_FOUND when missing, INVALID_ARGUMENT (with line and
/// column) when malformed. An empty file yields an empty map.
Result<YAML::Node> LoadYamlFile(const std::string& path);
/// Parses YAML text (`where` names it in messages).
Result<YAML::Node> ParseYaml(const std::string& text, std::string_view where);

/// INVALID_ARGUMENT naming the first key of `node` that is not in `allowed`,
/// or when `node` is neither null nor a map. `where` is e.g. "memory.yaml: ltm".
Status CheckKeys(const YAML::Node& node, std::initializer_list<std::string_view> allowed,
                 std::string_view where);

// Each Read* leaves *out unchanged when `key` is absent or null, and returns
// INVALID_ARGUMENT when present with the wrong type.
Status ReadString(const YAML::Node& node, const char* key, std::string* out, std::string_view where);
Status ReadDouble(const YAML::Node& node, const char* key, double* out, std::string_view where);
Status ReadInt(const YAML::Node& node, const char* key, std::int64_t* out, std::string_view where);
Status ReadInt(const YAML::Node& node, const char* key, int* out, std::string_view where);
Status ReadSize(const YAML::Node& node, const char* key, std::size_t* out, std::string_view where);
Status ReadBool(const YAML::Node& node, const char* key, bool* out, std::string_view where);
/// A number of seconds (fractions allowed), e.g. `idle_eviction_seconds: 1800`.
Status ReadSeconds(const YAML::Node& node, const char* key, std::chrono::milliseconds* out,
                   std::string_view where);

/// Strict whole-string parsers (no trailing garbage). INVALID_ARGUMENT naming `what`.
Result<double> ParseDouble(std::string_view text, std::string_view what);
Result<std::int64_t> ParseInt(std::string_view text, std::string_view what);
/// true/false/1/0/yes/no/on/off (case-insensitive).
Result<bool> ParseBool(std::string_view text, std::string_view what);

/// The variable's value when set (even if empty), else nullopt.
std::optional<std::string> GetEnv(const char* name);
/// Sets *out from the variable when it is set and non-empty; parse errors name the variable.
Status OverrideFromEnv(const char* name, std::string* out);
Status OverrideFromEnv(const char* name, double* out);
Status OverrideFromEnv(const char* name, std::int64_t* out);
Status OverrideFromEnv(const char* name, int* out);
Status OverrideFromEnv(const char* name, bool* out);

}  // namespace locomem::service
