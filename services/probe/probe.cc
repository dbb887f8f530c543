#include "probe.h"

#include <chrono>

#include "grpc/health/v1/health.grpc.pb.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::probe {
namespace {

std::string StatusName(grpc::health::v1::HealthCheckResponse::ServingStatus s) {
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(s);
}

struct Url {
  std::string scheme, host, path;
  int port = 0;
};

bool ParseUrl(const std::string& url, Url& out, std::string& error) {
  const auto sep = url.find("://");
  if (sep == std::string::npos) {
    error = "URL '" + url + "' has no scheme (expected http:// or https://)";
    return false;
  }
  out.scheme = url.substr(0, sep);
  if (out.scheme != "http" && out.scheme != "https") {
    error = "URL scheme '" + out.scheme + "' is not http or https";
    return false;
  }
  std::string rest = url.substr(sep + 3);
  const auto slash = rest.find('/');
  out.path = slash == std::string::npos ? "/" : rest.substr(slash);
  std::string hostport = rest.substr(0, slash);
  std::string port_text;
  if (!hostport.empty() && hostport.front() == '[') {  // [::1]:8080
    const auto close = hostport.find(']');
    out.host = hostport.substr(1, close - 1);
    if (close + 1 < hostport.size() && hostport[close + 1] == ':') port_text = hostport.substr(close + 2);
  } else if (const auto colon = hostport.rfind(':'); colon != std::string::npos) {
    out.host = hostport.substr(0, colon);
    port_text = hostport.substr(colon + 1);
  } else {
    out.host = hostport;
  }
  if (out.host.empty()) {
    error = "URL '" + url + "' has no host";
    return false;
  }
  out.port = out.scheme == "https" ? 443 : 80;
  if (!port_text.empty()) {
    try {
      out.port = std::stoi(port_text);
    } catch (const std::exception&) {
      error = "URL '" + url + "' has a bad port";
      return false;
    }
  }
  return true;
}

}  // namespace

ProbeResult ProbeGrpc(const ProbeOptions& options) {
  auto channel = security::MakeGrpcChannel(options.addr, options.tls);
  if (!channel.ok()) return {false, channel.status().ToString()};
  auto stub = grpc::health::v1::Health::NewStub(*channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<long>(options.timeout_seconds * 1000)));
  if (!options.token.empty()) security::AddBearerToken(ctx, options.token);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(options.service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&ctx, request, &response);
  const std::string what =
      options.addr + (options.service.empty() ? "" : " service '" + options.service + "'");
  if (!status.ok()) {
    return {false, what + ": health check failed: " + transport::FromGrpcStatus(status).ToString()};
  }
  const bool serving = response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  return {serving, what + " is " + StatusName(response.status())};
}

ProbeResult ProbeHttp(const ProbeOptions& options) {
  Url url;
  std::string error;
  if (!ParseUrl(options.http_url, url, error)) return {false, error};
  security::TlsClientConfig tls = options.tls;
  if (url.scheme == "http") {
    if (tls.enabled()) return {false, "--ca/--cert given for a plain http:// URL"};
  } else if (!tls.enabled()) {
    return {false, "https:// URL needs --ca FILE (the CA that signed the server certificate)"};
  }
  auto client = security::MakeHttpClient(url.host, url.port, tls);
  if (!client.ok()) return {false, client.status().ToString()};
  const auto timeout = std::chrono::milliseconds(static_cast<long>(options.timeout_seconds * 1000));
  (*client)->set_connection_timeout(timeout);
  (*client)->set_read_timeout(timeout);
  (*client)->set_write_timeout(timeout);
  httplib::Headers headers;
  if (!options.token.empty()) headers.emplace("Authorization", "Bearer " + options.token);
  auto res = (*client)->Get(url.path, headers);
  if (!res) return {false, options.http_url + ": request failed: " + httplib::to_string(res.error())};
  const bool ok = res->status >= 200 && res->status < 300;
  return {ok, options.http_url + ": HTTP " + std::to_string(res->status)};
}

}  // namespace locomem::probe
