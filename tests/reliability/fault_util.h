// Helpers of the fault-injection tests (docs/RELIABILITY.md): the real
// locomem-memory binary on a fixed loopback port (so that it can be killed
// and restarted where the prediction service expects it), its stub, small
// file and metric helpers.
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locomem/v1/memory.grpc.pb.h"
#include "support/process.h"

namespace locomem::testing {

struct MemoryProcessOptions {
  int port = 0;
  std::string db;        ///< SQLite file
  std::string log_file;  ///< appended
  std::vector<std::string> extra_args;
  std::optional<std::uint64_t> max_file_size;  ///< RLIMIT_FSIZE (disk full)
  std::optional<uid_t> uid;                    ///< run as (root only)
  std::optional<gid_t> gid;
  bool wait_serving = true;  ///< wait up to 60 s for health SERVING
};

/// Options with the three fields every test sets.
MemoryProcessOptions MemoryOptions(int port, std::string db, std::string log_file);

/// Starts locomem-memory; nullptr (test failure added) when it does not come up.
std::unique_ptr<ChildProcess> StartMemoryProcess(const MemoryProcessOptions& o);

std::unique_ptr<v1::MemoryService::Stub> MemoryStub(int port);

/// Writes `text` to `path` (test failure when it cannot).
void WriteTextFile(const std::string& path, const std::string& text);

/// The value of the first sample line starting with `series` (name plus an
/// optional label set, e.g. `x_total{code="OK"}`); nullopt when absent.
std::optional<double> MetricSample(const std::string& exposition, const std::string& series);

/// GET http://127.0.0.1:port/metrics (empty on failure).
std::string FetchMetrics(int http_port);

/// Leaves a SIGSTOP'd child running again when a test fails halfway.
class ContinueOnExit {
 public:
  explicit ContinueOnExit(ChildProcess* p) : p_(p) {}
  ~ContinueOnExit();
  ContinueOnExit(const ContinueOnExit&) = delete;
  ContinueOnExit& operator=(const ContinueOnExit&) = delete;

 private:
  ChildProcess* p_;
};

}  // namespace locomem::testing
