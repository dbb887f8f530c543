#include "locomem/config/environment.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

extern char** environ;  // POSIX: the process environment

namespace locomem::config {
Status Environment::BadValue(std::string_view name, std::string_view expected, std::string_view got) {
  return InvalidArgument("config: environment variable " + std::string(name) + " must be " +
                         std::string(expected) + ", got '" + std::string(got) + "'");
}

std::string OneOf(const std::vector<std::string>& labels) {
  std::string out = "one of ";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i > 0) out += i + 1 == labels.size() ? (labels.size() == 2 ? " or " : ", or ") : ", ";
    out += labels[i];
  }
  return out;
}

std::optional<std::int64_t> ParseInt(std::string_view text) {
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || p != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<double> ParseDouble(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<bool> ParseBool(std::string_view text) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return false;
  return std::nullopt;
}

Result<std::string> ReadSecretFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    const std::string why = err ? std::strerror(err) : "cannot open";
    if (err == EACCES) return PermissionDenied("secret file " + path + ": " + why);
    return NotFound("secret file " + path + ": " + why);
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  std::string value = buf.str();
  while (!value.empty() &&
         (value.back() == '\n' || value.back() == '\r' || value.back() == ' ' || value.back() == '\t')) {
    value.pop_back();
  }
  if (value.empty()) return InvalidArgument("secret file " + path + " is empty");
  return value;
}

Environment Environment::FromProcess() {
  std::map<std::string, std::string, std::less<>> vars;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string_view entry(*e);
    const auto eq = entry.find('=');
    if (eq == std::string_view::npos) continue;
    vars.emplace(std::string(entry.substr(0, eq)), std::string(entry.substr(eq + 1)));
  }
  return Environment(std::move(vars));
}

std::optional<std::string> Environment::Get(std::string_view name) const {
  const auto it = vars_.find(name);
  if (it == vars_.end()) return std::nullopt;
  return it->second;
}

std::string Environment::NonEmpty(std::string_view name) const {
  return Get(name).value_or("");
}

Status Environment::Override(std::string_view name, std::string* out) const {
  if (auto v = NonEmpty(name); !v.empty()) *out = std::move(v);
  return Status::Ok();
}

Status Environment::Override(std::string_view name, int* out) const {
  const std::string v = NonEmpty(name);
  if (v.empty()) return Status::Ok();
  const auto n = ParseInt(v);
  if (!n || *n < INT32_MIN || *n > INT32_MAX) return BadValue(name, "an integer", v);
  *out = static_cast<int>(*n);
  return Status::Ok();
}

Status Environment::Override(std::string_view name, double* out) const {
  const std::string v = NonEmpty(name);
  if (v.empty()) return Status::Ok();
  const auto d = ParseDouble(v);
  if (!d) return BadValue(name, "a number", v);
  *out = *d;
  return Status::Ok();
}

Status Environment::Override(std::string_view name, bool* out) const {
  const std::string v = NonEmpty(name);
  if (v.empty()) return Status::Ok();
  const auto b = ParseBool(v);
  if (!b) return BadValue(name, "true or false", v);
  *out = *b;
  return Status::Ok();
}

Status Environment::OverrideSeconds(std::string_view name, std::chrono::milliseconds* out) const {
  const std::string v = NonEmpty(name);
  if (v.empty()) return Status::Ok();
  const auto d = ParseDouble(v);
  if (!d || *d < 0) return BadValue(name, "a number of seconds >= 0", v);
  *out = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(*d * 1000)));
  return Status::Ok();
}

Result<std::string> Environment::Secret(std::string_view name) const {
  if (auto direct = NonEmpty(name); !direct.empty()) return direct;
  const std::string file_key = std::string(name) + "_FILE";
  if (auto file = NonEmpty(file_key); !file.empty()) {
    auto value = ReadSecretFile(file);
    if (!value.ok()) return value.status().WithContext(file_key);
    return value;
  }
  return NotFound("neither " + std::string(name) + " nor " + file_key + " is set");
}

}  // namespace locomem::config
