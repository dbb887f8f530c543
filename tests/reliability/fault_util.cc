#include "fault_util.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>

#include <fstream>

#include "support/ports.h"

namespace locomem::testing {

MemoryProcessOptions MemoryOptions(int port, std::string db, std::string log_file) {
  MemoryProcessOptions o;
  o.port = port;
  o.db = std::move(db);
  o.log_file = std::move(log_file);
  return o;
}

std::unique_ptr<ChildProcess> StartMemoryProcess(const MemoryProcessOptions& o) {
  ChildProcess::Options c;
  c.path = BinaryPath("services/memory/locomem-memory");
  c.args = {"--listen", LoopbackAddress(o.port), "--db", o.db};
  c.args.insert(c.args.end(), o.extra_args.begin(), o.extra_args.end());
  c.log_file = o.log_file;
  c.max_file_size = o.max_file_size;
  c.uid = o.uid;
  c.gid = o.gid;
  std::string error;
  auto p = ChildProcess::Start(c, &error);
  if (!p) {
    ADD_FAILURE() << "cannot start locomem-memory: " << error;
    return nullptr;
  }
  if (o.wait_serving && !WaitForGrpcServing(LoopbackAddress(o.port), std::chrono::seconds(60))) {
    ADD_FAILURE() << "locomem-memory did not become SERVING on port " << o.port << ":\n" << p->Log();
    return nullptr;
  }
  return p;
}

std::unique_ptr<v1::MemoryService::Stub> MemoryStub(int port) {
  return v1::MemoryService::NewStub(
      grpc::CreateChannel(LoopbackAddress(port), grpc::InsecureChannelCredentials()));
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::trunc);
  f << text;
  EXPECT_TRUE(f.good()) << "cannot write " << path;
}

std::optional<double> MetricSample(const std::string& exposition, const std::string& series) {
  std::size_t pos = 0;
  while ((pos = exposition.find(series, pos)) != std::string::npos) {
    const bool line_start = pos == 0 || exposition[pos - 1] == '\n';
    const std::size_t after = pos + series.size();
    if (line_start && after < exposition.size() && exposition[after] == ' ') {
      return std::stod(exposition.substr(after + 1));
    }
    pos = after;
  }
  return std::nullopt;
}

std::string FetchMetrics(int http_port) {
  httplib::Client http("127.0.0.1", http_port);
  http.set_read_timeout(20, 0);
  auto r = http.Get("/metrics");
  return r && r->status == 200 ? r->body : std::string();
}

ContinueOnExit::~ContinueOnExit() {
  if (p_) p_->Signal(SIGCONT);
}

}  // namespace locomem::testing
