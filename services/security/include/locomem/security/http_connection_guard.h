// Connection handling of the REST listeners that slow or greedy clients
// cannot take down (cpp-httplib 0.11 serves each connection on one pool
// thread and bounds only each single read, so a client that trickles one
// header line every 2 s keeps its thread for as long as it likes).
//
// MakeGuardedHttpServer returns an httplib::Server (or SSLServer) whose
// connections are read through a stream that enforces, per request:
//  * a deadline for the request line and headers (and the TLS handshake),
//  * a minimum average transfer rate for the body, measured from the end of
//    the headers once the header timeout has passed,
//  * a bound on each single read or write (no byte for that long: closed),
// and, per connection:
//  * a cap on the connections one client address holds at once (health
//    probes, GET /healthz and GET /readyz sent within a second, are served
//    one request each even over the cap, so that an attacker sharing the
//    probe's address cannot make the instance look dead),
// sends responses without delay (TCP_NODELAY), closes a connection with unread
// bytes by draining them for up to 2 s first (so that an early refusal is not
// lost to a reset), and runs them on a pool that grows on demand from `threads` up to
// `max_connections` threads, so that slow connections never queue the others.
//
// What a shed client sees: a header or body timeout or a too slow body gets
// `408` with the project's JSON error (status DEADLINE_EXCEEDED) and
// `Connection: close`; a client over its connection cap gets `503` (status
// UNAVAILABLE) with `Retry-After: 1` and `Connection: close`; a client that
// sends nothing at all is closed without an answer. Each shed calls
// `on_shed` with its reason (metrics).
//
// Integration (the REST gateway):
//   HttpConnectionLimits limits;            // from server.http_* config keys
//   auto server = security::MakeGuardedHttpServer(tls, limits, [&](HttpShedReason r) { ... });
//
// Thread safety: the server object is used as any httplib::Server; the guard's
// state is internally synchronised.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string_view>

#include "locomem/security/tls.h"
#include "locomem/status.h"

namespace locomem::security {

struct HttpConnectionLimits {
  /// Pool threads started with the server (the pool grows beyond on demand).
  std::size_t threads = 64;
  /// Connections served at once (pool threads at most); more wait for a thread.
  std::size_t max_connections = 512;
  /// Connections one client address may hold at once; 0 = no cap.
  std::size_t max_connections_per_client = 32;
  /// Request line + headers (and a TLS handshake) must arrive within this.
  std::chrono::milliseconds header_timeout{10000};
  /// No byte for this long while a request is read, or a response written: closed.
  std::chrono::milliseconds io_timeout{5000};
  /// Average body rate required once header_timeout has passed since the headers; 0 = none.
  double min_body_bytes_per_second = 1024;
  /// Idle time allowed between two requests of a keep-alive connection.
  std::chrono::milliseconds keep_alive_timeout{5000};
  /// SO_REUSEPORT on the listening socket (another process may then bind the
  /// same port and share its connections); off by default.
  bool reuse_port = false;
};

/// Why the guard closed a connection.
enum class HttpShedReason { kHeaderTimeout, kSlowBody, kIoTimeout, kTooManyConnections };
/// "header_timeout", "slow_body", "io_timeout", "too_many_connections" (metric label values).
std::string_view HttpShedReasonName(HttpShedReason reason);

/// INVALID_ARGUMENT naming the field when a limit is out of range.
Status ValidateHttpConnectionLimits(const HttpConnectionLimits& limits);

/// An httplib server (TLS per `tls`, as MakeHttpServer) with the guard above.
Result<std::unique_ptr<httplib::Server>> MakeGuardedHttpServer(
    const TlsServerConfig& tls, const HttpConnectionLimits& limits,
    std::function<void(HttpShedReason)> on_shed = {});

/// httplib listens with an accept queue of 5 (a compile-time constant of the
/// library): a burst of connections then has its SYNs dropped and each dropped
/// client retries after a second, health probes included. Call this after
/// binding a server made by MakeGuardedHttpServer to re-listen with `backlog`
/// (the kernel caps it at net.core.somaxconn).
Status WidenListenBacklog(httplib::Server& server, int backlog);

}  // namespace locomem::security
