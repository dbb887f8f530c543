#include "hostile_fixture.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "cert_fixture.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

// docs/SECURITY.md's token setup: one gateway token per site, scoped to the
// site's sessions and LTM namespace; an ops token; the link token.
std::string PredictionTokens() {
  return std::string("tokens:\n") + "  - {name: gateway-site-a, role: gateway, token: " + kSiteAToken +
         ", sessions: [\"site-a-*\"], namespaces: [\"site-a\", \"shared\"]}\n" +
         "  - {name: gateway-site-b, role: gateway, token: " + kSiteBGatewayToken +
         ", sessions: [\"site-b-*\"], namespaces: [\"site-b\", \"shared\"]}\n" +
         "  - {name: ops, role: admin, token: " + kOpsToken + "}\n";
}

std::string MemoryTokens() {
  return std::string("tokens:\n") + "  - {name: prediction, role: admin, token: " + kLinkToken + "}\n" +
         "  - {name: ops, role: admin, token: " + kOpsToken + "}\n";
}

// "key: value" lines as keys of a mapping two spaces in.
std::string Indented(const std::string& lines) {
  std::istringstream in(lines);
  std::string out;
  for (std::string line; std::getline(in, line);) out += "  " + line + "\n";
  return out;
}

}  // namespace

const char* TokenOf(Caller caller) {
  switch (caller) {
    case Caller::kAnonymous:
      return "";
    case Caller::kSiteA:
      return kSiteAToken;
    case Caller::kSiteB:
      return kSiteBGatewayToken;
    case Caller::kOps:
      return kOpsToken;
  }
  return "";
}

const char* CallerName(Caller caller) {
  switch (caller) {
    case Caller::kAnonymous:
      return "anonymous";
    case Caller::kSiteA:
      return "gateway-site-a";
    case Caller::kSiteB:
      return "gateway-site-b";
    case Caller::kOps:
      return "ops";
  }
  return "?";
}

std::string SmallGridJpeg(Mode mode) {
  const std::string big = GridJpeg(mode);
  const cv::Mat grid = cv::imdecode(std::vector<unsigned char>(big.begin(), big.end()), cv::IMREAD_COLOR);
  cv::Mat small;
  cv::resize(grid, small, cv::Size(96, 96), 0, 0, cv::INTER_AREA);
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", small, buf, {cv::IMWRITE_JPEG_QUALITY, 85});
  return {buf.begin(), buf.end()};
}

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

long ProcStatusKb(int pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

std::unique_ptr<Deployment> Deployment::Start(const DeploymentOptions& options) {
  std::unique_ptr<Deployment> d(new Deployment());
  const std::string dir = MakeTempDir("locomem-hostile");
  WriteTextFile(dir + "/memory-tokens.yaml", MemoryTokens());
  WriteTextFile(dir + "/tokens.yaml", PredictionTokens());
  WriteTextFile(dir + "/memory.token", std::string(kLinkToken) + "\n");

  Launch m;
  m.config_yaml = "security:\n  tokens_file: " + dir + "/memory-tokens.yaml\n" + options.memory_yaml;
  d->memory_ = StartMemoryService(m);
  if (!d->memory_) return nullptr;

  if (options.tls) {
    if (!Certs().error.empty()) {
      ADD_FAILURE() << Certs().error;
      return nullptr;
    }
    d->tls_ = TestClientTls();
  }
  Launch p;
  p.memory = d->memory_->grpc_address();
  p.probe_tls = d->tls_;
  p.server_yaml = options.server_yaml;
  p.env = options.prediction_env;
  // The shipped default bound on a live event's age (service_launch lifts it for other tests).
  p.env.try_emplace("LOCOMEM_MAX_EVENT_AGE_SECONDS", "86400");
  p.config_yaml = "security:\n  tokens_file: " + dir + "/tokens.yaml\n" +
                  (options.tls ? ServerTlsYaml() : "") + "memory:\n  remote:\n    token_file: " + dir +
                  "/memory.token\n" + Indented(options.prediction_memory_yaml) + options.prediction_yaml;
  d->prediction_ = StartPredictionService(p);
  if (!d->prediction_) return nullptr;
  d->prediction_channel_ = d->prediction_->Channel(d->tls_);
  d->memory_channel_ = d->memory_->Channel({});
  return d;
}

v1::PredictRequest Deployment::Event(const std::string& session, const std::string& ns,
                                     const std::string& event_id, double offset, Mode mode) {
  v1::PredictRequest r = PredictRequestFor(session, UnixNow() + offset, mode);
  r.set_namespace_(ns);
  r.set_event_id(event_id);
  return r;
}

grpc::Status Deployment::Predict(Caller caller, const v1::PredictRequest& request, v1::PredictResult* out) {
  auto stub = v1::PredictionService::NewStub(prediction_channel_);
  auto ctx = CallContext(TokenOf(caller));
  v1::PredictResult local;
  return stub->Predict(ctx.get(), request, out ? out : &local);
}

grpc::Status Deployment::Feedback(Caller caller, const v1::FeedbackRequest& request) {
  auto stub = v1::PredictionService::NewStub(prediction_channel_);
  auto ctx = CallContext(TokenOf(caller));
  v1::FeedbackResponse resp;
  return stub->SubmitFeedback(ctx.get(), request, &resp);
}

httplib::Result Deployment::Rest(Caller caller, const std::string& method, const std::string& path,
                                 const std::string& body, const std::string& content_type) {
  auto client = prediction_->Http(tls_);
  if (!client) return httplib::Result(nullptr, httplib::Error::Unknown);
  const httplib::Headers headers = Bearer(TokenOf(caller));
  if (method == "GET") return client->Get(path, headers);
  if (method == "DELETE") return client->Delete(path, headers);
  // httplib sends no Content-Type header for an empty one.
  return client->Post(path, headers, body, content_type);
}

std::unique_ptr<v1::MemoryService::Stub> Deployment::MemoryStub() {
  return v1::MemoryService::NewStub(memory_channel_);
}

std::map<std::string, Deployment::StmView> Deployment::StmSessions() {
  std::map<std::string, StmView> out;
  auto ctx = CallContext(kOpsToken);
  v1::ListSessionsRequest req;
  v1::ListSessionsResponse resp;
  const grpc::Status s = MemoryStub()->ListSessions(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  for (const auto& session : resp.sessions())
    out[session.session_id()] = {session.entries(), session.newest_timestamp()};
  return out;
}

std::optional<v1::LtmEvent> Deployment::LtmEvent(const std::string& id) {
  auto ctx = CallContext(kOpsToken);
  v1::GetLtmEventRequest req;
  req.set_id(id);
  v1::GetLtmEventResponse resp;
  const grpc::Status s = MemoryStub()->GetLtmEvent(ctx.get(), req, &resp);
  if (s.error_code() == grpc::StatusCode::NOT_FOUND) return std::nullopt;
  EXPECT_TRUE(s.ok()) << s.error_message();
  return resp.event();
}

std::map<std::string, long long> Deployment::LtmCounts() {
  std::map<std::string, long long> out;
  auto ctx = CallContext(kOpsToken);
  v1::GetLtmStatsRequest req;
  v1::GetLtmStatsResponse resp;
  const grpc::Status s = MemoryStub()->GetLtmStats(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  for (const auto& ns : resp.namespaces()) out[ns.namespace_()] = ns.events();
  return out;
}

v1::RunMaintenanceResponse Deployment::Maintain() {
  auto ctx = CallContext(kOpsToken);
  v1::RunMaintenanceRequest req;
  v1::RunMaintenanceResponse resp;
  const grpc::Status s = MemoryStub()->RunMaintenance(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return resp;
}

long Deployment::PredictionRssKb() const {
  return ProcStatusKb(prediction_->process->pid(), "VmRSS");
}

long Deployment::PredictionHwmKb() const {
  return ProcStatusKb(prediction_->process->pid(), "VmHWM");
}

double Deployment::HealthzMs(const std::string& source_address) const {
  auto client = security::MakeHttpClient("127.0.0.1", prediction_->http_port, tls_);
  if (!client.ok()) return -1;
  (*client)->set_connection_timeout(std::chrono::seconds(5));
  (*client)->set_read_timeout(std::chrono::seconds(5));
  if (!source_address.empty()) (*client)->set_interface(source_address);
  const auto start = std::chrono::steady_clock::now();
  auto r = (*client)->Get("/healthz");
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return (r && r->status == 200) ? ms : -1;
}

std::optional<double> Deployment::Metric(const std::string& sample) {
  auto r = Rest(Caller::kOps, "GET", "/metrics");
  if (!r || r->status != 200) return std::nullopt;
  std::istringstream in(r->body);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(sample + " ", 0) == 0) return std::stod(line.substr(sample.size() + 1));
  }
  return std::nullopt;
}

int ConnectLoopback(int port, const std::string& source_address) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  if (!source_address.empty()) {
    sockaddr_in local{};
    local.sin_family = AF_INET;
    ::inet_pton(AF_INET, source_address.c_str(), &local.sin_addr);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) {
      ::close(fd);
      return -1;
    }
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool SendAll(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

std::string ReadFor(int fd, std::chrono::milliseconds timeout) {
  std::string out;
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buf[4096];
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

int HttpStatusOf(const std::string& raw) {
  if (raw.rfind("HTTP/1.", 0) != 0 || raw.size() < 12) return -1;
  return std::atoi(raw.substr(9, 3).c_str());
}

v1::PredictRequest SmallEvent(const std::string& session, const std::string& ns, double offset) {
  v1::PredictRequest r = Deployment::Event(session, ns, "", offset);
  static const std::string grid = SmallGridJpeg();  // rendering one takes tens of milliseconds
  r.set_grid(grid);
  return r;
}

std::vector<v1::PredictResult> StreamEvents(Deployment& d, Caller caller,
                                            const std::vector<v1::PredictRequest>& requests) {
  auto stub = v1::PredictionService::NewStub(d.prediction().Channel(d.tls()));
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", std::string("Bearer ") + TokenOf(caller));
  auto stream = stub->StreamPredict(&ctx);
  std::thread writer([&] {
    for (const auto& r : requests)
      if (!stream->Write(r)) break;
    stream->WritesDone();
  });
  std::vector<v1::PredictResult> out;
  v1::PredictResult r;
  while (stream->Read(&r)) out.push_back(r);
  writer.join();
  EXPECT_TRUE(stream->Finish().ok());
  return out;
}

double StageMs(const v1::PredictResult& result, const std::string& stage) {
  for (const auto& t : result.timings())
    if (t.stage() == stage) return t.ms();
  return -1;
}

}  // namespace locomem::testing
