#include "prediction_test_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "grpc/health/v1/health.grpc.pb.h"
#include "locomem/synth/synth.h"
#include "support/ports.h"

namespace locomem::testing {

std::string SyntheticGridJpeg(Mode mode, std::uint64_t seed) {
  const cv::Mat grid = synth::TileGrid(synth::RenderFrames(mode, seed));
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", grid, buf, {cv::IMWRITE_JPEG_QUALITY, 88});
  return {buf.begin(), buf.end()};
}

std::vector<std::string> SyntheticFramesPng(Mode mode, std::uint64_t seed) {
  std::vector<std::string> out;
  for (const cv::Mat& f : synth::RenderFrames(mode, seed)) {
    std::vector<unsigned char> buf;
    cv::imencode(".png", f, buf);
    out.emplace_back(buf.begin(), buf.end());
  }
  return out;
}

std::chrono::system_clock::time_point DeadlineIn(double seconds) {
  return std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
}

std::string MakeTempDir(const std::string& prefix) {
  std::string templ = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  char* dir = mkdtemp(templ.data());
  return dir ? std::string(dir) : std::string();
}

v1::PredictRequest MakeRequest(const std::string& session, double timestamp, const std::string& command,
                               Mode mode, std::uint64_t seed) {
  v1::PredictRequest r;
  r.set_session_id(session);
  r.set_timestamp(timestamp);
  r.set_command(command);
  r.set_grid(SyntheticGridJpeg(mode, seed));
  return r;
}

std::string HealthStatus(const std::string& address, const std::string& service) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(2));
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse res;
  const grpc::Status s = stub->Check(&ctx, req, &res);
  if (!s.ok()) return "ERROR: " + s.error_message();
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(res.status());
}

std::unique_ptr<PredictionServer> PredictionServer::Start(const Options& options) {
  std::unique_ptr<PredictionServer> server(new PredictionServer());
  server->dir_ = MakeTempDir("locomem-pred");
  const std::string db = options.db.empty() ? server->dir_ + "/prediction.db" : options.db;
  for (int attempt = 0; attempt < 3; ++attempt) {
    server->grpc_port_ = PickFreePort();
    server->http_port_ = PickFreePort();
    ChildProcess::Options o;
    o.path = BinaryPath("services/prediction/locomem-prediction");
    o.args = {"--listen",      LoopbackAddress(server->grpc_port_),
              "--http-listen", LoopbackAddress(server->http_port_),
              "--memory",      options.memory,
              "--db",          db,
              "--workers",     "3"};
    o.args.insert(o.args.end(), options.extra_args.begin(), options.extra_args.end());
    o.env = options.env;
    // Most tests' events are recordings timed from 0 s: no bound on their age.
    if (!options.shipped_clock_policy) o.env.try_emplace("LOCOMEM_MAX_EVENT_AGE_SECONDS", "0");
    // Functional tests run beside other builds: no decision budget (events
    // wait up to their deadline) unless the test sets one.
    o.env.try_emplace("LOCOMEM_DECISION_BUDGET_MS", "0");
    o.log_file = server->dir_ + "/prediction.log";
    std::string error;
    server->process_ = ChildProcess::Start(o, &error);
    if (!server->process_) {
      ADD_FAILURE() << "cannot start locomem-prediction: " << error;
      return nullptr;
    }
    const bool up = options.wait_serving
                        ? WaitForGrpcServing(server->grpc_address(), std::chrono::seconds(60))
                        : WaitForPortOpen(server->http_port_, std::chrono::seconds(60));
    if (up && WaitForPortOpen(server->http_port_, std::chrono::seconds(30))) return server;
    if (server->process_->Running()) {
      ADD_FAILURE() << "locomem-prediction did not become ready:\n" << server->process_->Log();
      return nullptr;
    }
    // Exited: most likely a port race; retry with new ports.
  }
  ADD_FAILURE() << "locomem-prediction failed to start:\n" << server->process_->Log();
  return nullptr;
}

PredictionServer::~PredictionServer() {
  if (process_) process_->Terminate();
  std::error_code ec;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
}

std::string PredictionServer::grpc_address() const {
  return LoopbackAddress(grpc_port_);
}

std::shared_ptr<grpc::Channel> PredictionServer::Channel() const {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  return grpc::CreateCustomChannel(grpc_address(), grpc::InsecureChannelCredentials(), args);
}

std::unique_ptr<v1::PredictionService::Stub> PredictionServer::Stub() const {
  return v1::PredictionService::NewStub(Channel());
}

}  // namespace locomem::testing
