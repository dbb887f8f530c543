// locomem-probe: exits 0 when the target is SERVING (gRPC) or answers 2xx
// (HTTP), 1 otherwise; one line on stderr says why. Used by the Dockerfile
// HEALTHCHECK, compose healthchecks, Kubernetes exec probes and the .deb test.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "locomem/config/environment.h"
#include "locomem/logging.h"
#include "probe.h"

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-probe");
  locomem::probe::ProbeOptions o;
  bool tls = false;
  CLI::App app{"locomem-probe: health check of a locomem service (grpc.health.v1 or HTTP readiness URL)"};
  app.add_option("--addr", o.addr, "gRPC address HOST:PORT");
  app.add_option("--service", o.service, "health service name (default: the whole server)");
  app.add_option("--http", o.http_url, "HTTP(S) URL to GET instead, e.g. http://127.0.0.1:8080/readyz");
  app.add_flag("--tls", tls, "use TLS for gRPC (needs --ca)");
  app.add_option("--ca", o.tls.ca_file, "PEM CA that signed the server certificate")
      ->check(CLI::ExistingFile);
  app.add_option("--cert", o.tls.cert_file, "PEM client certificate (mTLS)")->check(CLI::ExistingFile);
  app.add_option("--key", o.tls.key_file, "PEM client key (mTLS)")->check(CLI::ExistingFile);
  app.add_option("--server-name", o.tls.server_name, "certificate name to verify instead of the host");
  app.add_option("--timeout", o.timeout_seconds, "seconds to wait for the answer")
      ->check(CLI::PositiveNumber);
  app.footer(
      "Bearer token (optional): environment LOCOMEM_PROBE_TOKEN or LOCOMEM_PROBE_TOKEN_FILE.\n"
      "Exit status: 0 serving, 1 not serving / unreachable / bad usage.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 1;  // 2 is reserved by Docker HEALTHCHECK: usage errors are 1 too
  }
  if (o.addr.empty() == o.http_url.empty()) {
    std::cerr << "locomem-probe: give exactly one of --addr HOST:PORT or --http URL\n";
    return 1;
  }
  if (!o.addr.empty()) {
    if (tls && !o.tls.enabled()) {
      std::cerr << "locomem-probe: --tls needs --ca FILE\n";
      return 1;
    }
    if (!tls && o.tls.enabled()) {
      std::cerr << "locomem-probe: --ca/--cert/--key need --tls for gRPC\n";
      return 1;
    }
  }
  if (auto token = locomem::config::Environment::FromProcess().Secret("LOCOMEM_PROBE_TOKEN"); token.ok())
    o.token = *token;
  const auto result = o.http_url.empty() ? locomem::probe::ProbeGrpc(o) : locomem::probe::ProbeHttp(o);
  std::cerr << "locomem-probe: " << result.message << "\n";
  return result.serving ? 0 : 1;
}
