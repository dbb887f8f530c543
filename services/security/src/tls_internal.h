// TLS helpers shared by the library's HTTP server factories (tls.cc,
// http_connection_guard.cc). Internal: not installed with the public headers.
#pragma once

#include <openssl/ssl.h>

#include "locomem/security/tls.h"

namespace locomem::security::internal {

/// Loads the server certificate, key and client CA of `tls` into `ctx`
/// (TLS >= 1.2, client certificates verified / required as configured).
bool SetupHttpSslContext(SSL_CTX& ctx, const TlsServerConfig& tls);

/// OpenSSL writes with write(2), not send(MSG_NOSIGNAL): a peer that closed
/// its end turns the next SSL_write into a SIGPIPE, whose default action
/// kills the process. Ignores it unless the program installed a handler.
void IgnoreSigpipeUnlessHandled();

}  // namespace locomem::security::internal
