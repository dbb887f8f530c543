#include "service_launch.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cert_fixture.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "locomem/synth/synth.h"
#include "support/ports.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

enum class Kind { kMemory, kPrediction };

std::unique_ptr<Service> Start(Kind kind, const Launch& launch) {
  auto svc = std::make_unique<Service>();
  const bool memory = kind == Kind::kMemory;
  svc->dir = MakeTempDir(memory ? "locomem-mem" : "locomem-pred");
  const std::string config = svc->dir + (memory ? "/memory.yaml" : "/prediction.yaml");
  // Short drain: the tests stop the servers with nothing in flight.
  std::string server_block = "server:\n  drain_timeout_ms: 1000\n";
  // Functional tests run beside other builds: no decision or speech budget
  // (events wait up to their deadline) unless the launch sets one.
  if (launch.server_yaml.find("decision_budget_ms") == std::string::npos)
    server_block += "  decision_budget_ms: 0\n";
  if (launch.server_yaml.find("speech_budget_ms") == std::string::npos)
    server_block += "  speech_budget_ms: 0\n";
  std::istringstream extra(launch.server_yaml);
  for (std::string line; std::getline(extra, line);) server_block += "  " + line + "\n";
  WriteTextFile(config, (memory ? "shutdown_grace_seconds: 1\n" : server_block) + launch.config_yaml);
  svc->log_file = svc->dir + "/service.log";
  for (int attempt = 0; attempt < 4; ++attempt) {
    svc->grpc_port = PickFreePort();
    ChildProcess::Options o;
    o.path = BinaryPath(memory ? "services/memory/locomem-memory" : "services/prediction/locomem-prediction");
    o.args = {"--config", config, "--listen", LoopbackAddress(svc->grpc_port)};
    if (memory) {
      o.args.insert(o.args.end(), {"--db", svc->dir + "/ltm.db"});
    } else {
      svc->http_port = PickFreePort();
      o.args.insert(o.args.end(), {"--http-listen", LoopbackAddress(svc->http_port), "--memory",
                                   launch.memory, "--db", svc->dir + "/prediction.db", "--workers", "2"});
    }
    o.args.insert(o.args.end(), launch.args.begin(), launch.args.end());
    o.env = launch.env;
    // The tests' events are recordings timed from 0 s: no bound on their age
    // unless the launch sets one.
    if (!memory) o.env.try_emplace("LOCOMEM_MAX_EVENT_AGE_SECONDS", "0");
    o.log_file = svc->log_file;
    std::string error;
    svc->process = ChildProcess::Start(o, &error);
    if (!svc->process) {
      ADD_FAILURE() << "cannot start " << o.path << ": " << error;
      return nullptr;
    }
    // The port first: a health call before the server listens would put the
    // channel into reconnect backoff (seconds) although the server is up soon after.
    WaitUntil(
        [&] {
          return !svc->process->Running() || WaitForPortOpen(svc->grpc_port, std::chrono::milliseconds(20));
        },
        std::chrono::seconds(90));
    const auto channel = svc->Channel(launch.probe_tls);
    const bool up = channel && WaitUntil([&] { return !svc->process->Running() || HealthServing(channel); },
                                         std::chrono::seconds(90));
    const bool http_up = memory || (up && WaitForPortOpen(svc->http_port, std::chrono::seconds(30)));
    if (up && http_up && svc->process->Running()) return svc;
    if (svc->process->Running()) {
      ADD_FAILURE() << o.path << " did not become SERVING:\n" << svc->Log();
      return nullptr;
    }
    const std::string log = svc->Log();
    if (log.find("cannot listen") == std::string::npos && log.find("cannot bind") == std::string::npos) {
      ADD_FAILURE() << o.path << " exited:\n" << log;
      return nullptr;
    }
    svc->process.reset();  // a port race: retry with new ports
  }
  ADD_FAILURE() << "no free ports after 4 attempts";
  return nullptr;
}

}  // namespace

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string WriteTokenFile(const std::string& dir, const std::string& extra) {
  const std::string path = dir + "/tokens.yaml";
  WriteTextFile(path, std::string("tokens:\n") +                                               //
                          "  - {name: gw-a, role: gateway, token: " + kGatewayToken + "}\n" +  //
                          "  - {name: ops, role: admin, token: " + kAdminToken + "}\n" +       //
                          "  - {name: gw-b, role: gateway, token: " + kSiteBToken +
                          ", sessions: [\"site-b-*\"]}\n" + extra);
  return path;
}

security::TlsClientConfig TestClientTls(bool with_cert) {
  security::TlsClientConfig t;
  t.ca_file = Certs().ca_crt;
  t.server_name = "localhost";
  if (with_cert) {
    t.cert_file = Certs().client_crt;
    t.key_file = Certs().client_key;
  }
  return t;
}

std::string ServerTlsYaml(bool client_ca, bool require_client_cert) {
  std::string y =
      "  tls:\n    cert_file: " + Certs().server_crt + "\n    key_file: " + Certs().server_key + "\n";
  if (client_ca) y += "    client_ca_file: " + Certs().ca_crt + "\n";
  if (require_client_cert) y += "    require_client_cert: true\n";
  return y;
}

std::string Service::grpc_address() const {
  return LoopbackAddress(grpc_port);
}

std::string Service::Log() const {
  return ReadTextFile(log_file);
}

std::shared_ptr<grpc::Channel> Service::Channel(const security::TlsClientConfig& tls) const {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  auto channel = security::MakeGrpcChannel(grpc_address(), tls, args);
  if (!channel.ok()) {
    ADD_FAILURE() << channel.status().ToString();
    return nullptr;
  }
  return *channel;
}

std::unique_ptr<httplib::Client> Service::Http(const security::TlsClientConfig& tls) const {
  auto client = security::MakeHttpClient("127.0.0.1", http_port, tls);
  if (!client.ok()) {
    ADD_FAILURE() << client.status().ToString();
    return nullptr;
  }
  (*client)->set_connection_timeout(std::chrono::seconds(10));
  (*client)->set_read_timeout(std::chrono::seconds(30));
  (*client)->set_write_timeout(std::chrono::seconds(30));
  return std::move(client).value();
}

Service::~Service() {
  if (process && process->Running() && !process->Terminate(std::chrono::seconds(20))) process->Kill();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::remove_all(dir, ec);
}

std::unique_ptr<Service> StartMemoryService(const Launch& launch) {
  return Start(Kind::kMemory, launch);
}

std::unique_ptr<Service> StartPredictionService(const Launch& launch) {
  return Start(Kind::kPrediction, launch);
}

bool HealthServing(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  return stub->Check(&ctx, req, &resp).ok() &&
         resp.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

std::string GridJpeg(Mode mode, std::uint64_t seed) {
  const cv::Mat grid = synth::TileGrid(synth::RenderFrames(mode, seed));
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", grid, buf, {cv::IMWRITE_JPEG_QUALITY, 88});
  return {buf.begin(), buf.end()};
}

v1::PredictRequest PredictRequestFor(const std::string& session, double timestamp, Mode mode,
                                     std::uint64_t seed) {
  v1::PredictRequest r;
  r.set_session_id(session);
  r.set_timestamp(timestamp);
  r.set_command("walk straight ahead along the corridor");
  r.set_grid(GridJpeg(mode, seed));
  return r;
}

std::string Base64(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string PredictJsonFor(const std::string& session, double timestamp, Mode mode, std::uint64_t seed) {
  return "{\"session_id\":\"" + session + "\",\"timestamp\":" + std::to_string(timestamp) +
         ",\"command\":\"walk straight ahead along the corridor\",\"grid\":\"" +
         Base64(GridJpeg(mode, seed)) + "\"}";
}

std::unique_ptr<grpc::ClientContext> CallContext(const std::string& token) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  if (!token.empty()) security::AddBearerToken(*ctx, token);
  return ctx;
}

httplib::Headers Bearer(const std::string& token) {
  if (token.empty()) return {};
  return {{"Authorization", "Bearer " + token}};
}

}  // namespace locomem::testing
