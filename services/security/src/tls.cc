#include "locomem/security/tls.h"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include "tls_internal.h"

namespace locomem::security {
namespace {

Result<std::string> ReadPem(const std::string& path, const char* what) {
  if (path.empty()) return InvalidArgument(std::string(what) + " path is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(std::string(what) + " " + path + " cannot be read");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (buf.str().find("-----BEGIN") == std::string::npos) {
    return InvalidArgument(std::string(what) + " " + path + " is not PEM");
  }
  return buf.str();
}

std::string OpenSslError() {
  const unsigned long err = ERR_get_error();
  if (err == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(err, buf, sizeof(buf));
  ERR_clear_error();
  return buf;
}

}  // namespace

namespace internal {

// Loads the server certificate, key and client CA into a fresh SSL_CTX.
bool SetupHttpSslContext(SSL_CTX& ctx, const TlsServerConfig& tls) {
  SSL_CTX_set_min_proto_version(&ctx, TLS1_2_VERSION);
  SSL_CTX_set_options(&ctx, SSL_OP_NO_COMPRESSION | SSL_OP_NO_SESSION_RESUMPTION_ON_RENEGOTIATION);
  if (SSL_CTX_use_certificate_chain_file(&ctx, tls.cert_file.c_str()) != 1 ||
      SSL_CTX_use_PrivateKey_file(&ctx, tls.key_file.c_str(), SSL_FILETYPE_PEM) != 1 ||
      SSL_CTX_check_private_key(&ctx) != 1) {
    return false;
  }
  if (!tls.client_ca_file.empty()) {
    if (SSL_CTX_load_verify_locations(&ctx, tls.client_ca_file.c_str(), nullptr) != 1) return false;
    STACK_OF(X509_NAME)* names = SSL_load_client_CA_file(tls.client_ca_file.c_str());
    if (names == nullptr) return false;
    SSL_CTX_set_client_CA_list(&ctx, names);  // takes ownership
    int mode = SSL_VERIFY_PEER;
    if (tls.require_client_cert) mode |= SSL_VERIFY_FAIL_IF_NO_PEER_CERT;
    SSL_CTX_set_verify(&ctx, mode, nullptr);
  } else {
    SSL_CTX_set_verify(&ctx, SSL_VERIFY_NONE, nullptr);
  }
  return true;
}

// OpenSSL writes with write(2), not send(MSG_NOSIGNAL) as httplib does on
// plain sockets: a peer that closed its end turns the next SSL_write into a
// SIGPIPE, whose default action kills the process. Ignore it (the write then
// fails with EPIPE and httplib drops the connection), unless the program
// installed its own handler.
void IgnoreSigpipeUnlessHandled() {
  struct sigaction current {};
  if (sigaction(SIGPIPE, nullptr, &current) == 0 && current.sa_handler == SIG_DFL) {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, nullptr);
  }
}

}  // namespace internal

Status ValidateTlsServerConfig(const TlsServerConfig& tls) {
  if (!tls.enabled()) {
    if (!tls.key_file.empty() || !tls.client_ca_file.empty() || tls.require_client_cert) {
      return InvalidArgument("tls: key_file/client_ca_file/require_client_cert set without cert_file");
    }
    return Status::Ok();
  }
  if (tls.key_file.empty()) return InvalidArgument("tls: cert_file is set but key_file is not");
  if (tls.require_client_cert && tls.client_ca_file.empty()) {
    return InvalidArgument(
        "tls: require_client_cert needs client_ca_file (the CA that signs client certificates)");
  }
  LOCOMEM_ASSIGN_OR_RETURN(std::string cert_pem, ReadPem(tls.cert_file, "tls certificate"));
  LOCOMEM_ASSIGN_OR_RETURN(std::string key_pem, ReadPem(tls.key_file, "tls private key"));
  if (!tls.client_ca_file.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string ca_pem, ReadPem(tls.client_ca_file, "tls client CA"));
  }
  BIO* cert_bio = BIO_new_mem_buf(cert_pem.data(), static_cast<int>(cert_pem.size()));
  X509* cert = PEM_read_bio_X509(cert_bio, nullptr, nullptr, nullptr);
  BIO_free(cert_bio);
  if (cert == nullptr) return InvalidArgument("tls certificate " + tls.cert_file + ": " + OpenSslError());
  BIO* key_bio = BIO_new_mem_buf(key_pem.data(), static_cast<int>(key_pem.size()));
  EVP_PKEY* key = PEM_read_bio_PrivateKey(key_bio, nullptr, nullptr, nullptr);
  BIO_free(key_bio);
  OPENSSL_cleanse(key_pem.data(), key_pem.size());
  if (key == nullptr) {
    X509_free(cert);
    return InvalidArgument("tls private key " + tls.key_file +
                           " cannot be parsed (encrypted keys are not supported)");
  }
  const bool match = X509_check_private_key(cert, key) == 1;
  EVP_PKEY_free(key);
  X509_free(cert);
  ERR_clear_error();
  if (!match)
    return InvalidArgument("tls private key " + tls.key_file + " does not match certificate " +
                           tls.cert_file);
  return Status::Ok();
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeGrpcServerCredentials(const TlsServerConfig& tls) {
  LOCOMEM_RETURN_IF_ERROR(ValidateTlsServerConfig(tls));
  if (!tls.enabled()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options;
  LOCOMEM_ASSIGN_OR_RETURN(std::string cert, ReadPem(tls.cert_file, "tls certificate"));
  LOCOMEM_ASSIGN_OR_RETURN(std::string key, ReadPem(tls.key_file, "tls private key"));
  options.pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  if (tls.client_ca_file.empty()) {
    options.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(options.pem_root_certs, ReadPem(tls.client_ca_file, "tls client CA"));
    options.client_certificate_request = tls.require_client_cert
                                             ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                             : GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  auto creds = grpc::SslServerCredentials(options);
  OPENSSL_cleanse(options.pem_key_cert_pairs.front().private_key.data(),
                  options.pem_key_cert_pairs.front().private_key.size());
  return creds;
}

Result<std::shared_ptr<grpc::ChannelCredentials>> MakeGrpcChannelCredentials(const TlsClientConfig& tls) {
  if (!tls.enabled()) {
    if (!tls.cert_file.empty()) return InvalidArgument("tls client: cert_file set without ca_file");
    return grpc::InsecureChannelCredentials();
  }
  grpc::SslCredentialsOptions options;
  LOCOMEM_ASSIGN_OR_RETURN(options.pem_root_certs, ReadPem(tls.ca_file, "tls CA"));
  if (!tls.cert_file.empty() || !tls.key_file.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(options.pem_cert_chain, ReadPem(tls.cert_file, "tls client certificate"));
    LOCOMEM_ASSIGN_OR_RETURN(options.pem_private_key, ReadPem(tls.key_file, "tls client key"));
  }
  return grpc::SslCredentials(options);
}

Result<std::shared_ptr<grpc::Channel>> MakeGrpcChannel(const std::string& target, const TlsClientConfig& tls,
                                                       grpc::ChannelArguments args) {
  LOCOMEM_ASSIGN_OR_RETURN(auto creds, MakeGrpcChannelCredentials(tls));
  if (tls.enabled() && !tls.server_name.empty()) args.SetSslTargetNameOverride(tls.server_name);
  return grpc::CreateCustomChannel(target, creds, args);
}

void AddBearerToken(grpc::ClientContext& context, const std::string& token) {
  context.AddMetadata("authorization", "Bearer " + token);
}

Result<std::unique_ptr<httplib::Server>> MakeHttpServer(const TlsServerConfig& tls) {
  LOCOMEM_RETURN_IF_ERROR(ValidateTlsServerConfig(tls));
  if (!tls.enabled()) return std::make_unique<httplib::Server>();
  internal::IgnoreSigpipeUnlessHandled();
  auto server = std::make_unique<httplib::SSLServer>(
      [tls](SSL_CTX& ctx) { return internal::SetupHttpSslContext(ctx, tls); });
  if (!server->is_valid()) return InvalidArgument("tls: cannot set up the HTTPS server: " + OpenSslError());
  return std::unique_ptr<httplib::Server>(std::move(server));
}

Result<std::unique_ptr<httplib::Client>> MakeHttpClient(const std::string& host, int port,
                                                        const TlsClientConfig& tls) {
  if (!tls.enabled()) return std::make_unique<httplib::Client>(host, port);
  LOCOMEM_ASSIGN_OR_RETURN(std::string ca, ReadPem(tls.ca_file, "tls CA"));
  internal::IgnoreSigpipeUnlessHandled();
  const std::string name = tls.server_name.empty() ? host : tls.server_name;
  const std::string url = "https://" + name + ":" + std::to_string(port);
  std::unique_ptr<httplib::Client> client;
  if (!tls.cert_file.empty()) {
    client = std::make_unique<httplib::Client>(url, tls.cert_file, tls.key_file);
  } else {
    client = std::make_unique<httplib::Client>(url);
  }
  client->set_ca_cert_path(tls.ca_file);
  client->enable_server_certificate_verification(true);
  if (name != host) client->set_hostname_addr_map({{name, host}});
  return client;
}

}  // namespace locomem::security
