// Helpers of the prediction service tests: synthetic frames (locomem_synth),
// and a running locomem-prediction binary on loopback ports.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "locomem/modes.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "support/process.h"

namespace locomem::testing {

/// A 700x700 JPEG grid of nine synthetic frames of `mode`.
std::string SyntheticGridJpeg(Mode mode, std::uint64_t seed = 1);
/// Nine PNG frames of `mode`.
std::vector<std::string> SyntheticFramesPng(Mode mode, std::uint64_t seed = 1);

/// A locomem-prediction child process with its ports.
class PredictionServer {
 public:
  struct Options {
    std::string memory = "embedded";  ///< or HOST:PORT
    std::string db;                   ///< default: a file in a fresh temp dir
    std::vector<std::string> extra_args;
    std::map<std::string, std::string> env;
    bool wait_serving = true;
    /// false: events of any age are accepted (LOCOMEM_MAX_EVENT_AGE_SECONDS=0),
    /// for tests whose events are recordings timed from 0 s; true: the
    /// shipped clock policy, as a client meets it.
    bool shipped_clock_policy = false;
  };
  /// Starts the binary (retrying with new ports when a port is taken) and
  /// waits until gRPC health is SERVING (unless wait_serving is false, then
  /// until the REST port is open). Fails the current test on error.
  static std::unique_ptr<PredictionServer> Start(const Options& options);
  ~PredictionServer();

  [[nodiscard]] std::string grpc_address() const;
  [[nodiscard]] int grpc_port() const { return grpc_port_; }
  [[nodiscard]] int http_port() const { return http_port_; }
  [[nodiscard]] std::string http_base() const { return "http://127.0.0.1:" + std::to_string(http_port_); }
  ChildProcess& process() { return *process_; }
  [[nodiscard]] const std::string& dir() const { return dir_; }

  std::shared_ptr<grpc::Channel> Channel() const;
  std::unique_ptr<v1::PredictionService::Stub> Stub() const;

 private:
  PredictionServer() = default;
  std::unique_ptr<ChildProcess> process_;
  std::string dir_;
  int grpc_port_ = 0;
  int http_port_ = 0;
};

/// A deadline `seconds` from now for client contexts.
std::chrono::system_clock::time_point DeadlineIn(double seconds);

/// A fresh temporary directory (removed by the OS's tmp cleaning; tests remove what they can).
std::string MakeTempDir(const std::string& prefix);

/// A PredictRequest with a synthetic grid.
v1::PredictRequest MakeRequest(const std::string& session, double timestamp, const std::string& command,
                               Mode mode, std::uint64_t seed = 1);

/// grpc.health.v1 Check; returns the status name ("SERVING", "NOT_SERVING", or "ERROR: ...").
std::string HealthStatus(const std::string& address, const std::string& service = "");

}  // namespace locomem::testing
