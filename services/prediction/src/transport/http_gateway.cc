#include "locomem/prediction/http_gateway.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "locomem/prediction/rest_body.h"
#include "locomem/prediction/rest_request.h"
#include "locomem/rest/http_error.h"
#include "locomem/rest/http_guard.h"
#include "locomem/service/result_convert.h"
#include "locomem/transport/http_status.h"

namespace locomem::prediction {
namespace {

using google::protobuf::Message;

constexpr const char* kJson = "application/json";

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Status, body and X-Locomem-Status of the one mapping (locomem/transport/http_status.h).
void SendError(httplib::Response& res, const Status& status) {
  rest::WriteHttpError(res, status);
}

/// What httplib refused before any handler ran, by the status it chose
/// (httplib 0.11 answers 400, 404, 413, 414 and 416 itself). Each is a Status
/// of its own cause; an unexpected status is an internal error.
Status HttplibRefusal(const httplib::Request& req, int http_status, std::size_t max_body_bytes) {
  switch (http_status) {
    case 400:
      // httplib refuses a multipart body it cannot split before any handler runs.
      if (req.is_multipart_form_data()) {
        return InvalidArgument(
            "malformed multipart/form-data body: the boundary is missing or does not match, or a part is not "
            "terminated");
      }
      return InvalidArgument("HTTP error 400");
    case 404:
      return NotFound("no such route");
    case 413:
      return PayloadTooLarge("request body larger than the configured limit of " +
                             std::to_string(max_body_bytes) + " bytes (server.http_max_body_bytes)");
    case 414:
      return {StatusCode::kInvalidArgument, "HTTP error 414", StatusReason::kUriTooLong};
    case 416:
      return {StatusCode::kInvalidArgument, "HTTP error 416", StatusReason::kRangeNotSatisfiable};
    default:
      return Internal("HTTP error " + std::to_string(http_status));
  }
}

template <typename T>
void SendResult(httplib::Response& res, const Result<T>& r) {
  // A shed or capped request may come back: say when (as the rate limits do).
  if (!r.ok())
    return rest::WriteHttpError(res, r.status(),
                                r.status().code() == StatusCode::kResourceExhausted ? 1.0 : 0.0);
  auto json = service::ApiJson(*r);
  if (!json.ok()) return rest::WriteHttpError(res, json.status());
  res.status = 200;
  res.set_content(*json, kJson);
}

/// The call of an admitted REST caller.
CallContext HttpContext(const rest::Caller& caller) {
  CallContext c;
  c.transport = "http";
  c.principal = caller.principal();
  return c;
}

}  // namespace

HttpGateway::HttpGateway(PredictionLogic& logic, PredictionMetrics& metrics,
                         std::function<HealthView()> health, Options options,
                         std::shared_ptr<const security::ServerSecurity> security)
    : logic_(logic),
      metrics_(metrics),
      health_(std::move(health)),
      options_(std::move(options)),
      security_(std::move(security)) {
  // Deadlines, minimum rates, per-address caps and an elastic pool under httplib (docs/SECURITY.md).
  auto made = security::MakeGuardedHttpServer(
      options_.tls, options_.connections, [&metrics = metrics_](security::HttpShedReason reason) {
        metrics.CountShedConnection(security::HttpShedReasonName(reason));
      });
  if (made.ok()) {
    server_ = std::move(made).value();
  } else {
    init_status_ = made.status().WithContext("REST listener");
    server_ = std::make_unique<httplib::Server>();  // never bound: Bind() reports init_status_
  }
  server_->set_payload_max_length(options_.max_body_bytes);
  Routes();
}

HttpGateway::~HttpGateway() {
  Stop();
}

Status HttpGateway::Bind(const std::string& host, int port) {
  LOCOMEM_RETURN_IF_ERROR(init_status_);
  if (port == 0) {
    port_ = server_->bind_to_any_port(host);
    if (port_ <= 0) return Unavailable("cannot bind the REST listener on " + host);
  } else {
    if (!server_->bind_to_port(host, port)) {
      return Unavailable("cannot bind the REST listener on " + host + ":" + std::to_string(port) +
                         " (address in use or not local)");
    }
    port_ = port;
  }
  // A burst of connections must not have its SYNs dropped (1 s retries).
  return security::WidenListenBacklog(*server_, static_cast<int>(options_.connections.max_connections));
}

void HttpGateway::Start() {
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

void HttpGateway::Stop() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

void HttpGateway::Routes() {
  httplib::Server& s = *server_;
  // Tokens, roles and the per-client limit from the headers, before any body is read.
  rest::HttpGuard guard(s, security_);

  // Errors by canonical code, for every failed request (also those httplib itself answers).
  s.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    // Every error response is written by rest::WriteHttpError, which names its code.
    if (res.status >= 400) metrics_.CountErrorNamed("http", res.get_header_value(transport::kStatusHeader));
    spdlog::debug("http {} {} -> {}", req.method, req.path, res.status);
  });

  // Fills the JSON error shape for errors raised by httplib itself (413, unknown routes, ...).
  s.set_error_handler(
      httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        SendError(res, HttplibRefusal(req, res.status, options_.max_body_bytes));
        return httplib::Server::HandlerResponse::Handled;
      }));
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unexpected error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    spdlog::error("REST handler raised: {}", what);
    SendError(res, Internal("internal error"));
  });

  // The handler's duration by route, for admitted callers (a refused one never reaches it).
  // Bodies are read by the handlers through a ContentReader: at most
  // max_body_bytes are kept whatever the framing (chunked included).
  auto timed = [this](std::string route, auto handler) {
    return [this, route = std::move(route), handler](const httplib::Request& req, httplib::Response& res,
                                                     const auto&... reader_and_caller) {
      const auto start = std::chrono::steady_clock::now();
      handler(req, res, reader_and_caller...);
      metrics_.ObserveHttp(route, req.method, res.status,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    };
  };
  // The body as `multipart_allowed` permits, or the response (415/413/400) written.
  auto read_body = [this](const httplib::Request& req, httplib::Response& res,
                          const httplib::ContentReader& reader,
                          bool multipart_allowed) -> std::optional<std::pair<BodyKind, RestBody>> {
    const auto kind = ClassifyContentType(req.get_header_value("Content-Type"), multipart_allowed);
    // A refused body is still read (and dropped, up to the limit), so that the
    // client gets the refusal instead of a reset connection.
    auto body = ReadRestBody(req, res, reader, kind.ok() ? *kind : BodyKind::kJson, options_.max_body_bytes,
                             kind.ok());
    // An unsupported type is the answer, unless the body was too large as well.
    if (!body.ok() && (kind.ok() || body.status().code() == StatusCode::kResourceExhausted)) {
      // Unread bytes may follow: this connection cannot carry another request.
      res.set_header("Connection", "close");
      SendError(res, body.status());
      return std::nullopt;
    }
    if (!kind.ok()) {
      SendError(res, kind.status());  // 415
      return std::nullopt;
    }
    return std::make_pair(*kind, std::move(body).value());
  };

  guard.Post("/v1/predict",
             timed("/v1/predict",
                   [this, read_body](const httplib::Request& req, httplib::Response& res,
                                     const httplib::ContentReader& reader, const rest::Caller& caller) {
                     auto body = read_body(req, res, reader, /*multipart_allowed=*/true);
                     if (!body) return;
                     RestDefaults defaults;
                     defaults.now = UnixNow();
                     auto parsed = body->first == BodyKind::kMultipart
                                       ? ParsePredictForm(body->second.parts, defaults)
                                       : ParsePredictJson(body->second.json, defaults);
                     if (!parsed.ok()) return SendError(res, parsed.status());
                     if (!caller.AdmitSession(parsed->session_id(), res)) return;
                     auto result = logic_.Predict(std::move(parsed).value(), HttpContext(caller));
                     if (result.ok()) res.set_header("X-Request-Id", result->request_id());
                     SendResult(res, result);
                   }));

  guard.Get(R"(/v1/sessions/([^/]+))",
            timed("/v1/sessions/{id}",
                  [this](const httplib::Request& req, httplib::Response& res, const rest::Caller& caller) {
                    v1::GetSessionRequest r;
                    r.set_session_id(req.matches[1]);
                    if (!caller.AdmitSession(r.session_id(), res)) return;
                    SendResult(res, logic_.GetSession(r, HttpContext(caller)));
                  }));
  guard.Delete(R"(/v1/sessions/([^/]+))",
               timed("/v1/sessions/{id}",
                     [this](const httplib::Request& req, httplib::Response& res, const rest::Caller& caller) {
                       v1::EndSessionRequest r;
                       r.set_session_id(req.matches[1]);
                       if (!caller.AdmitSession(r.session_id(), res)) return;
                       SendResult(res, logic_.EndSession(r, HttpContext(caller)));
                     }));

  guard.Post("/v1/feedback",
             timed("/v1/feedback",
                   [this, read_body](const httplib::Request& req, httplib::Response& res,
                                     const httplib::ContentReader& reader, const rest::Caller& caller) {
                     auto body = read_body(req, res, reader, /*multipart_allowed=*/false);
                     if (!body) return;
                     auto parsed = ParseFeedbackJson(body->second.json);
                     if (!parsed.ok()) return SendError(res, parsed.status());
                     if (!caller.AdmitSession(parsed->session_id(), res)) return;
                     SendResult(res, logic_.SubmitFeedback(*parsed, HttpContext(caller)));
                   }));

  DecisionRoutes(guard);

  s.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(R"({"status":"ok"})", kJson);
  });
  s.Get("/readyz", [this](const httplib::Request&, httplib::Response& res) {
    const HealthView h = health_();
    const bool ready = h.serving && !h.draining && !h.overloaded;
    nlohmann::json body = {{"status", h.draining           ? "draining"
                                      : !h.serving         ? "not_serving"
                                      : h.overloaded       ? "overloaded"
                                      : h.memory_reachable ? "serving"
                                                           : "degraded"},
                           {"memory", h.memory_reachable ? "reachable" : "unreachable"},
                           {"memory_mode", h.memory_remote ? "remote" : "embedded"}};
    res.status = ready ? 200 : 503;
    res.set_content(body.dump(), kJson);
  });
  s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    // Gauges of state that changes without events (idle queues, evicted sessions): read now.
    metrics_.SetPendingEvents(static_cast<double>(logic_.pending()));
    metrics_.SetSessions("pipeline", static_cast<double>(logic_.SessionStateCount()));
    res.set_content(metrics_.Serialize(), "text/plain; version=0.0.4; charset=utf-8");
  });
}

}  // namespace locomem::prediction
