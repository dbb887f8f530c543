#include "test_servers.h"

#include <grpcpp/ext/health_check_service_server_builder_option.h>
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>

#include "locomem/rest/http_guard.h"
#include "locomem/transport/grpc_status.h"
#include "support/ports.h"

namespace locomem::testing {

using security::Role;

security::TokenStore TestTokens() {
  security::TokenStore tokens;
  EXPECT_TRUE(tokens.AddToken("gw-a", Role::kGateway, kGatewayToken).ok());
  EXPECT_TRUE(tokens.AddToken("ops", Role::kAdmin, kAdminToken).ok());
  EXPECT_TRUE(tokens.AddToken("gw-b", Role::kGateway, kSiteBToken, {{"site-b-*"}, {}}).ok());
  return tokens;
}

void GuardedPrediction::Store(const std::string& what) {
  std::lock_guard lock(mu_);
  stored_.push_back(what);
}

std::vector<std::string> GuardedPrediction::stored() const {
  std::lock_guard lock(mu_);
  return stored_;
}

grpc::Status GuardedPrediction::Predict(grpc::ServerContext* ctx, const v1::PredictRequest* req,
                                        v1::PredictResult* out) {
  ++handler_calls_;
  auto caller = security_->Admit(ctx, "/locomem.v1.PredictionService/Predict", req->session_id());
  if (!caller.ok()) return transport::ToGrpcStatus(caller.status());
  const security::Principal& who = *caller;
  Store("predict:" + req->session_id());
  out->set_session_id(req->session_id());
  out->set_event_id(who.name + "|" + who.client_identity);  // echo the caller for the tests
  return grpc::Status::OK;
}

grpc::Status GuardedPrediction::StreamPredict(
    grpc::ServerContext* ctx, grpc::ServerReaderWriter<v1::PredictResult, v1::PredictRequest>* stream) {
  ++handler_calls_;
  v1::PredictRequest req;
  while (stream->Read(&req)) {
    auto s = security_->Admit(ctx, "/locomem.v1.PredictionService/StreamPredict", req.session_id());
    v1::PredictResult out;
    out.set_session_id(req.session_id());
    if (!s.ok()) {
      // Per-event refusal: the event is answered with the reason, the stream stays open.
      out.set_fallback_reason(std::string(StatusCodeName(s.status().code())));
    } else {
      Store("stream:" + req.session_id());
    }
    stream->Write(out);
  }
  return grpc::Status::OK;
}

grpc::Status GuardedPrediction::GetSession(grpc::ServerContext* ctx, const v1::GetSessionRequest* req,
                                           v1::GetSessionResponse* out) {
  ++handler_calls_;
  if (auto s = security_->Admit(ctx, "/locomem.v1.PredictionService/GetSession", req->session_id()); !s.ok())
    return transport::ToGrpcStatus(s.status());
  out->set_session_id(req->session_id());
  return grpc::Status::OK;
}

grpc::Status GuardedPrediction::EndSession(grpc::ServerContext* ctx, const v1::EndSessionRequest* req,
                                           v1::EndSessionResponse* out) {
  ++handler_calls_;
  if (auto s = security_->Admit(ctx, "/locomem.v1.PredictionService/EndSession", req->session_id()); !s.ok())
    return transport::ToGrpcStatus(s.status());
  Store("end:" + req->session_id());
  out->set_existed(true);
  return grpc::Status::OK;
}

grpc::Status GuardedPrediction::SubmitFeedback(grpc::ServerContext* ctx, const v1::FeedbackRequest* req,
                                               v1::FeedbackResponse* out) {
  ++handler_calls_;
  if (auto s = security_->Admit(ctx, "/locomem.v1.PredictionService/SubmitFeedback", req->session_id());
      !s.ok()) {
    return transport::ToGrpcStatus(s.status());
  }
  Store("feedback:" + req->session_id());
  out->set_event_id(req->event_id());
  return grpc::Status::OK;
}

TestGrpcServer::~TestGrpcServer() {
  if (server) server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
}

std::unique_ptr<TestGrpcServer> TestGrpcServer::Start(security::SecurityConfig config,
                                                      security::TokenStore tokens) {
  auto t = std::make_unique<TestGrpcServer>();
  auto sec = security::ServerSecurity::Create(std::move(config), std::move(tokens), "test-grpc");
  if (!sec.ok()) {
    ADD_FAILURE() << sec.status().ToString();
    return nullptr;
  }
  t->security = *sec;
  t->prediction = std::make_unique<GuardedPrediction>(t->security.get());
  t->memory = std::make_unique<v1::MemoryService::Service>();
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  if (auto s = t->security->AddListeningPort(builder, "127.0.0.1:0", &t->port); !s.ok()) {
    ADD_FAILURE() << s.ToString();
    return nullptr;
  }
  builder.RegisterService(t->prediction.get());
  builder.RegisterService(t->memory.get());
  t->server = builder.BuildAndStart();
  if (!t->server || t->port == 0) {
    ADD_FAILURE() << "gRPC test server did not start";
    return nullptr;
  }
  t->server->GetHealthCheckService()->SetServingStatus(true);
  return t;
}

TestHttpServer::~TestHttpServer() {
  if (server) server->stop();
  if (thread.joinable()) thread.join();
}

std::vector<std::string> TestHttpServer::Stored() const {
  std::lock_guard lock(mu);
  return stored;
}

std::vector<std::string> TestHttpServer::Callers() const {
  std::lock_guard lock(mu);
  return callers;
}

std::unique_ptr<TestHttpServer> TestHttpServer::Start(security::SecurityConfig config,
                                                      security::TokenStore tokens) {
  auto t = std::make_unique<TestHttpServer>();
  auto sec = security::ServerSecurity::Create(std::move(config), std::move(tokens), "test-http");
  if (!sec.ok()) {
    ADD_FAILURE() << sec.status().ToString();
    return nullptr;
  }
  t->security = *sec;
  auto server = security::MakeHttpServer(t->security->config().tls);
  if (!server.ok()) {
    ADD_FAILURE() << server.status().ToString();
    return nullptr;
  }
  t->server = std::move(*server);
  rest::HttpGuard guard(*t->server, t->security);
  TestHttpServer* self = t.get();
  auto store = [self](const std::string& what) {
    std::lock_guard lock(self->mu);
    self->stored.push_back(what);
  };
  guard.Post("/v1/predict", [self, store](const httplib::Request&, httplib::Response& res,
                                          const httplib::ContentReader& reader, const rest::Caller& caller) {
    ++self->handler_calls;
    std::string body;
    reader([&body](const char* data, std::size_t n) {
      body.append(data, n);
      return true;
    });
    // The test body is {"session_id":"<id>"}; a real service parses JSON properly.
    const auto key = body.find("\"session_id\":\"");
    const auto start = key == std::string::npos ? key : key + 14;
    const std::string session =
        start == std::string::npos ? "" : body.substr(start, body.find('"', start) - start);
    if (!caller.AdmitSession(session, res)) return;
    {
      std::lock_guard lock(self->mu);
      self->callers.push_back(caller.principal() ? caller.principal()->name : "(no security)");
    }
    store("predict:" + session);
    res.set_content("{\"session_id\":\"" + session + "\"}", "application/json");
  });
  guard.Get(R"(/v1/sessions/([^/]+))",
            [self](const httplib::Request& req, httplib::Response& res, const rest::Caller& caller) {
              ++self->handler_calls;
              if (!caller.AdmitSession(req.matches[1].str(), res)) return;
              res.set_content("{\"session_id\":\"" + req.matches[1].str() + "\"}", "application/json");
            });
  guard.Delete(R"(/v1/sessions/([^/]+))", [self, store](const httplib::Request& req, httplib::Response& res,
                                                        const rest::Caller& caller) {
    ++self->handler_calls;
    if (!caller.AdmitSession(req.matches[1].str(), res)) return;
    store("delete:" + req.matches[1].str());
    res.set_content("{}", "application/json");
  });
  t->server->Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("ok", "text/plain");
  });
  t->server->Get("/metrics", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("locomem_up 1\n", "text/plain");
  });
  t->port = t->server->bind_to_any_port("127.0.0.1");
  if (t->port <= 0) {
    ADD_FAILURE() << "HTTP test server cannot bind";
    return nullptr;
  }
  t->thread = std::thread([self] { self->server->listen_after_bind(); });
  if (!WaitForPortOpen(t->port, std::chrono::seconds(20))) {
    ADD_FAILURE() << "HTTP test server did not start listening";
    return nullptr;
  }
  return t;
}

}  // namespace locomem::testing
