#include <openssl/ssl.h>
#include <openssl/x509v3.h>

#include <algorithm>
#include <cstdio>

#include "locomem/security/tls.h"

namespace locomem::security {
namespace {

void AddUnique(std::vector<std::string>& out, std::string value) {
  if (!value.empty() && std::find(out.begin(), out.end(), value) == out.end())
    out.push_back(std::move(value));
}

std::string IpToString(const ASN1_OCTET_STRING* ip) {
  const unsigned char* d = ASN1_STRING_get0_data(ip);
  const int len = ASN1_STRING_length(ip);
  char buf[64];
  if (len == 4) {
    std::snprintf(buf, sizeof(buf), "%u.%u.%u.%u", d[0], d[1], d[2], d[3]);
    return buf;
  }
  if (len == 16) {
    std::string out;
    for (int i = 0; i < 16; i += 2) {
      std::snprintf(buf, sizeof(buf), "%s%x", i ? ":" : "", (d[i] << 8) | d[i + 1]);
      out += buf;
    }
    return out;
  }
  return {};
}

}  // namespace

std::vector<std::string> GrpcPeerIdentities(const grpc::AuthContext& auth) {
  std::vector<std::string> out;
  // Only a verified certificate yields these properties; gRPC sets them after
  // the handshake checked the chain against the configured client CA.
  for (const auto& v : auth.FindPropertyValues("x509_common_name"))
    AddUnique(out, std::string(v.data(), v.size()));
  for (const auto& v : auth.FindPropertyValues("x509_subject_alternative_name")) {
    AddUnique(out, std::string(v.data(), v.size()));
  }
  return out;
}

std::vector<std::string> HttpPeerIdentities(const httplib::Request& req) {
  std::vector<std::string> out;
  if (req.ssl == nullptr) return out;
  SSL* ssl = const_cast<SSL*>(req.ssl);
  if (SSL_get_verify_result(ssl) != X509_V_OK) return out;
  X509* cert = SSL_get1_peer_certificate(ssl);
  if (cert == nullptr) return out;
  char cn[256];
  if (X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, cn, sizeof(cn)) > 0)
    AddUnique(out, cn);
  auto* names = static_cast<GENERAL_NAMES*>(X509_get_ext_d2i(cert, NID_subject_alt_name, nullptr, nullptr));
  if (names != nullptr) {
    for (int i = 0; i < sk_GENERAL_NAME_num(names); ++i) {
      const GENERAL_NAME* n = sk_GENERAL_NAME_value(names, i);
      if (n->type == GEN_DNS || n->type == GEN_URI || n->type == GEN_EMAIL) {
        const ASN1_IA5STRING* s = n->d.ia5;
        AddUnique(out, std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(s)),
                                   static_cast<size_t>(ASN1_STRING_length(s))));
      } else if (n->type == GEN_IPADD) {
        AddUnique(out, IpToString(n->d.ip));
      }
    }
    GENERAL_NAMES_free(names);
  }
  X509_free(cert);
  return out;
}

std::string PeerHost(std::string_view peer) {
  if (auto colon = peer.find(':'); colon != std::string_view::npos &&
                                   (peer.substr(0, colon) == "ipv4" || peer.substr(0, colon) == "ipv6")) {
    peer.remove_prefix(colon + 1);
  }
  if (!peer.empty() && peer.front() == '[') {
    const auto close = peer.find(']');
    return std::string(peer.substr(1, close == std::string_view::npos ? peer.size() - 1 : close - 1));
  }
  if (auto colon = peer.rfind(':'); colon != std::string_view::npos) peer = peer.substr(0, colon);
  return std::string(peer);
}

}  // namespace locomem::security
