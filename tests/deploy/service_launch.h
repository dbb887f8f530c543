// The REAL locomem-memory and locomem-prediction binaries for the deploy
// tests, started with a config file (security section included), extra
// environment (tokens, keys) and TLS-aware health polling (health is public,
// but a server that requires client certificates needs one even for that).
// Plus the small clients the tests use: TLS channels, HTTPS clients, test
// tokens and synthetic frames.
#pragma once

#include <grpcpp/grpcpp.h>
#include <httplib.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "locomem/modes.h"
#include "locomem/security/tls.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "support/process.h"

namespace locomem::testing {

void WriteTextFile(const std::string& path, const std::string& text);
// ReadTextFile: support/process.h.

/// <dir>/tokens.yaml: gw-a (gateway, any session), ops (admin), gw-b (gateway,
/// sessions "site-b-*"), tokens of test_servers.h; `extra` is appended (e.g.
/// an `identities:` list).
std::string WriteTokenFile(const std::string& dir, const std::string& extra = "");

/// A client config that trusts the test CA (server name "localhost"); with
/// the test client certificate (CN gateway-01, SAN gw-01.site-a) when `with_cert`.
security::TlsClientConfig TestClientTls(bool with_cert = false);
/// `security.tls` YAML for the test server certificate (+ client CA / required).
std::string ServerTlsYaml(bool client_ca = false, bool require_client_cert = false);

struct Launch {
  std::string config_yaml;  ///< written to <dir>/<name>.yaml and passed as --config
  /// prediction only: more keys of the `server:` mapping, one "key: value" per line.
  std::string server_yaml;
  std::map<std::string, std::string> env;  ///< extra environment (tokens, keys)
  std::vector<std::string> args;           ///< extra flags
  security::TlsClientConfig probe_tls;     ///< how the launcher reaches the health service
  std::string memory = "embedded";         ///< prediction only: --memory
};

/// A running service binary; killed (SIGTERM, then SIGKILL) on destruction.
struct Service {
  std::unique_ptr<ChildProcess> process;
  std::string dir;
  std::string log_file;
  int grpc_port = 0;
  int http_port = 0;  // prediction only
  [[nodiscard]] std::string grpc_address() const;
  [[nodiscard]] std::string Log() const;
  [[nodiscard]] std::shared_ptr<grpc::Channel> Channel(const security::TlsClientConfig& tls) const;
  /// An httplib client (https with `tls` enabled) with 30 s timeouts.
  [[nodiscard]] std::unique_ptr<httplib::Client> Http(const security::TlsClientConfig& tls) const;
  ~Service();
};

/// Starts locomem-memory / locomem-prediction on free loopback ports (retrying
/// on port races) and waits for SERVING. nullptr with ADD_FAILURE otherwise.
std::unique_ptr<Service> StartMemoryService(const Launch& launch);
std::unique_ptr<Service> StartPredictionService(const Launch& launch);

/// grpc.health.v1 says SERVING within 2 s.
bool HealthServing(const std::shared_ptr<grpc::Channel>& channel);

/// Nine synthetic frames of `mode` tiled into a 700x700 JPEG grid.
std::string GridJpeg(Mode mode, std::uint64_t seed = 1);
v1::PredictRequest PredictRequestFor(const std::string& session, double timestamp, Mode mode,
                                     std::uint64_t seed = 1);
/// The REST JSON body of the same request (grid base64).
std::string PredictJsonFor(const std::string& session, double timestamp, Mode mode, std::uint64_t seed = 1);
std::string Base64(const std::string& bytes);

/// A client context with a 30 s deadline and, when non-empty, the bearer token.
std::unique_ptr<grpc::ClientContext> CallContext(const std::string& token);
/// httplib headers with "Authorization: Bearer <token>" (none for "").
httplib::Headers Bearer(const std::string& token);

}  // namespace locomem::testing
