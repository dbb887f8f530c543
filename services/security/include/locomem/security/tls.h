// TLS for gRPC and REST, server and client side, and the verified identity of
// a mutual-TLS client.
//
// Server integration (memory/prediction services):
//   auto creds = security::MakeGrpcServerCredentials(cfg.tls);      // Result<>
//   builder.AddListeningPort(addr, *creds);
//   (or let ServerSecurity::AddListeningPort do it together with token auth)
//   auto http = security::MakeHttpServer(cfg.tls);                  // httplib::Server or SSLServer
// Client integration (CLI, prediction -> memory, tests):
//   auto channel = security::MakeGrpcChannel("host:port", client_tls);
//
// Certificates and keys are read from files (PEM); private key bytes are never
// logged. Thread safety: all functions are stateless.
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/security/server_credentials.h>
#include <httplib.h>

#include <memory>
#include <string>
#include <vector>

#include "locomem/status.h"

namespace locomem::security {

struct TlsServerConfig {
  std::string cert_file;             // PEM server certificate chain; empty = plaintext
  std::string key_file;              // PEM private key
  std::string client_ca_file;        // PEM CA that signs client certificates (mTLS)
  bool require_client_cert = false;  // true: refuse clients without a valid certificate
  [[nodiscard]] bool enabled() const { return !cert_file.empty(); }
};

struct TlsClientConfig {
  std::string ca_file;      // PEM CA that signed the server; empty = plaintext
  std::string cert_file;    // optional client certificate (mTLS)
  std::string key_file;     // its private key
  std::string server_name;  // name to verify instead of the dialled host ("" = host)
  [[nodiscard]] bool enabled() const { return !ca_file.empty(); }
};

/// Checks that the files exist and belong together (key matches cert,
/// require_client_cert has a CA). INVALID_ARGUMENT / NOT_FOUND otherwise.
Status ValidateTlsServerConfig(const TlsServerConfig& tls);

/// InsecureServerCredentials when TLS is off; SslServerCredentials otherwise,
/// with client certificates requested-and-verified when a client CA is set and
/// required when require_client_cert is true
/// (GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY).
Result<std::shared_ptr<grpc::ServerCredentials>> MakeGrpcServerCredentials(const TlsServerConfig& tls);

/// InsecureChannelCredentials when `tls` is off; SslCredentials otherwise.
Result<std::shared_ptr<grpc::ChannelCredentials>> MakeGrpcChannelCredentials(const TlsClientConfig& tls);

/// A channel to `target` with the credentials above; applies server_name as
/// the SSL target-name override. `args` may carry other channel arguments.
Result<std::shared_ptr<grpc::Channel>> MakeGrpcChannel(const std::string& target, const TlsClientConfig& tls,
                                                       grpc::ChannelArguments args = {});

/// Adds "authorization: Bearer <token>" to one call (works on plaintext and TLS
/// channels; gRPC call credentials would silently drop it on plaintext).
void AddBearerToken(grpc::ClientContext& context, const std::string& token);

/// An httplib::Server when TLS is off, else an httplib::SSLServer (TLS >= 1.2)
/// that verifies client certificates against client_ca_file and, when
/// require_client_cert is set, refuses a handshake without one.
/// With TLS (here and in MakeHttpClient) SIGPIPE is set to ignored when it
/// still has its default action: OpenSSL writes with write(2), and a peer
/// that closed its end would otherwise kill the process.
Result<std::unique_ptr<httplib::Server>> MakeHttpServer(const TlsServerConfig& tls);

/// An httplib client for "host", "port" honouring `tls` (CA verification,
/// optional client certificate). Timeouts are left to the caller.
Result<std::unique_ptr<httplib::Client>> MakeHttpClient(const std::string& host, int port,
                                                        const TlsClientConfig& tls);

/// Verified identities of the peer: the certificate subject CN followed by its
/// subject alternative names (DNS, URI, email, IP), without duplicates. Empty
/// for plaintext or for TLS clients without a certificate.
std::vector<std::string> GrpcPeerIdentities(const grpc::AuthContext& auth);
std::vector<std::string> HttpPeerIdentities(const httplib::Request& req);

/// The peer host without the port: "ipv4:127.0.0.1:5555" -> "127.0.0.1",
/// "ipv6:[::1]:5555" -> "::1". Used as the rate-limit key of anonymous clients.
std::string PeerHost(std::string_view grpc_peer);

}  // namespace locomem::security
