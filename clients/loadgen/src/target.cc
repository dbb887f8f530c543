#include "locomem/loadgen/target.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>

namespace locomem::loadgen {

std::string Target::address() const {
  if (unix_socket) return "unix:" + host;
  if (host.find(':') != std::string::npos) return "[" + host + "]:" + std::to_string(port);
  return host + ":" + std::to_string(port);
}

Result<Target> ParseTarget(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  Target t;
  if (text.starts_with("unix:")) {
    t.unix_socket = true;
    t.host = std::string(text.substr(5));
    if (t.host.empty()) return InvalidArgument("target " + quoted + " names no socket path");
    return t;
  }
  std::string_view port_text;
  if (text.starts_with("[")) {
    const auto close = text.find(']');
    if (close == std::string_view::npos) return InvalidArgument("target " + quoted + " has no closing ']'");
    t.host = std::string(text.substr(1, close - 1));
    if (close + 1 >= text.size() || text[close + 1] != ':') {
      return InvalidArgument("target " + quoted + " needs a port: [ADDRESS]:PORT");
    }
    port_text = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos)
      return InvalidArgument("target " + quoted + " needs a port: HOST:PORT");
    t.host = std::string(text.substr(0, colon));
    if (t.host.find(':') != std::string::npos) {
      return InvalidArgument("target " + quoted + ": write IPv6 addresses in brackets, e.g. [::1]:50051");
    }
    port_text = text.substr(colon + 1);
  }
  if (t.host.empty()) return InvalidArgument("target " + quoted + " names no host");
  int port = 0;
  const auto [ptr, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || ptr != port_text.data() + port_text.size() || port < 1 || port > 65535) {
    return InvalidArgument("target " + quoted + " has an invalid port (expected 1..65535)");
  }
  t.port = port;
  return t;
}

bool IsLoopbackHost(std::string_view host) {
  std::string lower(host);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower.ends_with(".")) lower.pop_back();
  if (lower == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, lower.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, lower.c_str(), &v6) == 1) {
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    if (IN6_IS_ADDR_V4MAPPED(&v6)) return v6.s6_addr[12] == 127;
  }
  return false;
}

Status CheckTargetAllowed(const Target& target, bool allow_remote) {
  if (target.unix_socket || allow_remote || IsLoopbackHost(target.host)) return Status::Ok();
  return PermissionDenied("refusing to load '" + target.host +
                          "': it is not a loopback address (localhost, 127.0.0.0/8, ::1); pass "
                          "--allow-remote to load a server you are responsible for");
}

}  // namespace locomem::loadgen
