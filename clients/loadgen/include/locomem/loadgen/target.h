// Parsing of --target and the loopback-only safety check.
//
// A load generator pointed at someone else's server is an attack, so
// locomem-loadgen refuses every target that is not this machine's loopback
// interface unless the user says otherwise (--allow-remote).
//
// Thread safety: pure functions.
#pragma once

#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem::loadgen {

struct Target {
  std::string host;  ///< without brackets for IPv6; the socket path for unix:
  int port = 0;      ///< 0 for unix: targets
  bool unix_socket = false;
  /// The address in the form gRPC and httplib expect ("host:port", "[::1]:port", "unix:/path").
  [[nodiscard]] std::string address() const;
};

/// Accepts "host:port", "[v6addr]:port" and "unix:/path". INVALID_ARGUMENT
/// (quoting the text) for a missing host or port, or a port outside 1..65535.
Result<Target> ParseTarget(std::string_view text);

/// True for "localhost" (any case, optional trailing dot), IPv4 127.0.0.0/8,
/// IPv6 ::1 and IPv4-mapped ::ffff:127.x.y.z. Names are not resolved: a name
/// that could point anywhere is not loopback.
bool IsLoopbackHost(std::string_view host);

/// OK when the target is loopback (or a unix socket) or `allow_remote` is
/// set; PERMISSION_DENIED naming the host and the flag otherwise.
Status CheckTargetAllowed(const Target& target, bool allow_remote);

}  // namespace locomem::loadgen
