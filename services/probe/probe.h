// Health checks behind locomem-probe: grpc.health.v1 Check over plaintext or
// (m)TLS, or an HTTP(S) GET of a readiness URL.
#pragma once

#include <string>

#include "locomem/security/tls.h"

namespace locomem::probe {

struct ProbeOptions {
  std::string addr;      // gRPC HOST:PORT
  std::string service;   // health service name ("" = whole server)
  std::string http_url;  // http(s)://HOST:PORT/path; set = HTTP mode
  security::TlsClientConfig tls;
  std::string token;  // optional bearer token
  double timeout_seconds = 3;
};

struct ProbeResult {
  bool serving = false;
  std::string message;  // one line for stderr
};

/// grpc.health.v1.Health/Check with a deadline; serving only for SERVING.
ProbeResult ProbeGrpc(const ProbeOptions& options);
/// GET http_url; serving only for a 2xx answer.
ProbeResult ProbeHttp(const ProbeOptions& options);

}  // namespace locomem::probe
