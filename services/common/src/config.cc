#include "locomem/service/config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace locomem::service {
namespace {

std::string Where(std::string_view where, const char* key) {
  return std::string(where) + (where.empty() ? "" : ": ") + key;
}

std::string Mark(const YAML::Mark& m) {
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) + ")";
}

Result<std::string> ScalarOf(const YAML::Node& node, const char* key, std::string_view where) {
  const YAML::Node v = node[key];
  if (!v.IsScalar()) return InvalidArgument(Where(where, key) + " must be a scalar value" + Mark(v.Mark()));
  return v.Scalar();
}

bool Present(const YAML::Node& node, const char* key) {
  // A missing key of a const node is an "invalid" node whose type queries
  // throw: check IsDefined() before anything else.
  if (!node.IsDefined() || !node.IsMap()) return false;
  const YAML::Node v = node[key];
  return v.IsDefined() && !v.IsNull();
}

}  // namespace

Result<YAML::Node> ParseYaml(const std::string& text, std::string_view where) {
  try {
    YAML::Node root = YAML::Load(text);
    if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return root;
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string(where) + ": invalid YAML: " + e.msg + Mark(e.mark));
  }
}

Result<YAML::Node> LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot read config file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseYaml(ss.str(), path);
}

Status CheckKeys(const YAML::Node& node, std::initializer_list<std::string_view> allowed,
                 std::string_view where) {
  if (!node.IsDefined() || node.IsNull()) return Status::Ok();
  if (!node.IsMap()) return InvalidArgument(std::string(where) + " must be a mapping" + Mark(node.Mark()));
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>("");
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return InvalidArgument(std::string(where) + ": unknown key '" + key + "'" + Mark(kv.first.Mark()) +
                             " (allowed: " + list + ")");
    }
  }
  return Status::Ok();
}

Result<double> ParseDouble(std::string_view text, std::string_view what) {
  std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    return InvalidArgument(std::string(what) + ": '" + s + "' is not a number");
  }
  return v;
}

Result<std::int64_t> ParseInt(std::string_view text, std::string_view what) {
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || p != text.data() + text.size()) {
    return InvalidArgument(std::string(what) + ": '" + std::string(text) + "' is not an integer");
  }
  return v;
}

Result<bool> ParseBool(std::string_view text, std::string_view what) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  return InvalidArgument(std::string(what) + ": '" + std::string(text) + "' is not a boolean");
}

Status ReadString(const YAML::Node& node, const char* key, std::string* out, std::string_view where) {
  if (!Present(node, key)) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(*out, ScalarOf(node, key, where));
  return Status::Ok();
}

Status ReadDouble(const YAML::Node& node, const char* key, double* out, std::string_view where) {
  if (!Present(node, key)) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(auto s, ScalarOf(node, key, where));
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseDouble(s, Where(where, key)));
  return Status::Ok();
}

Status ReadInt(const YAML::Node& node, const char* key, std::int64_t* out, std::string_view where) {
  if (!Present(node, key)) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(auto s, ScalarOf(node, key, where));
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseInt(s, Where(where, key)));
  return Status::Ok();
}

Status ReadInt(const YAML::Node& node, const char* key, int* out, std::string_view where) {
  std::int64_t v = *out;
  LOCOMEM_RETURN_IF_ERROR(ReadInt(node, key, &v, where));
  if (v < INT32_MIN || v > INT32_MAX) return InvalidArgument(Where(where, key) + " is out of range");
  *out = static_cast<int>(v);
  return Status::Ok();
}

Status ReadSize(const YAML::Node& node, const char* key, std::size_t* out, std::string_view where) {
  auto v = static_cast<std::int64_t>(*out);
  LOCOMEM_RETURN_IF_ERROR(ReadInt(node, key, &v, where));
  if (v < 0) return InvalidArgument(Where(where, key) + " must not be negative");
  *out = static_cast<std::size_t>(v);
  return Status::Ok();
}

Status ReadBool(const YAML::Node& node, const char* key, bool* out, std::string_view where) {
  if (!Present(node, key)) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(auto s, ScalarOf(node, key, where));
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseBool(s, Where(where, key)));
  return Status::Ok();
}

Status ReadSeconds(const YAML::Node& node, const char* key, std::chrono::milliseconds* out,
                   std::string_view where) {
  double secs = static_cast<double>(out->count()) / 1000.0;
  LOCOMEM_RETURN_IF_ERROR(ReadDouble(node, key, &secs, where));
  if (secs < 0) return InvalidArgument(Where(where, key) + " must not be negative");
  *out = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(secs * 1000.0)));
  return Status::Ok();
}

std::optional<std::string> GetEnv(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr) return std::nullopt;
  return std::string(v);
}

Status OverrideFromEnv(const char* name, std::string* out) {
  auto v = GetEnv(name);
  if (v && !v->empty()) *out = *v;
  return Status::Ok();
}

Status OverrideFromEnv(const char* name, double* out) {
  auto v = GetEnv(name);
  if (!v || v->empty()) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseDouble(*v, name));
  return Status::Ok();
}

Status OverrideFromEnv(const char* name, std::int64_t* out) {
  auto v = GetEnv(name);
  if (!v || v->empty()) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseInt(*v, name));
  return Status::Ok();
}

Status OverrideFromEnv(const char* name, int* out) {
  std::int64_t v = *out;
  LOCOMEM_RETURN_IF_ERROR(OverrideFromEnv(name, &v));
  if (v < INT32_MIN || v > INT32_MAX) return InvalidArgument(std::string(name) + " is out of range");
  *out = static_cast<int>(v);
  return Status::Ok();
}

Status OverrideFromEnv(const char* name, bool* out) {
  auto v = GetEnv(name);
  if (!v || v->empty()) return Status::Ok();
  LOCOMEM_ASSIGN_OR_RETURN(*out, ParseBool(*v, name));
  return Status::Ok();
}

}  // namespace locomem::service
