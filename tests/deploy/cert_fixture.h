// Test certificates generated with the openssl CLI at test time: a CA, a
// server certificate for localhost/127.0.0.1, a client certificate
// (CN gateway-01, SAN DNS:gw-01.site-a) and a client certificate from a
// different ("rogue") CA that the servers must refuse.
#pragma once

#include <string>

namespace locomem::testing {

struct TestCerts {
  std::string dir;
  std::string ca_crt;
  std::string server_crt, server_key;
  std::string client_crt, client_key;
  std::string rogue_crt, rogue_key;
  std::string error;  // non-empty when generation failed
};

/// Generated once per test binary into a fresh temp directory.
const TestCerts& Certs();

/// Creates a fresh temp directory (mkdtemp) with `prefix`.
std::string MakeTempDir(const std::string& prefix);

}  // namespace locomem::testing
