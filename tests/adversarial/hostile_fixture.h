// The deployment the adversarial suite attacks: the REAL locomem-memory and
// locomem-prediction binaries on loopback, prediction -> memory over gRPC with
// the link token, access control configured as docs/SECURITY.md shows it (a
// gateway token per site, scoped to the site's sessions and namespace, an ops
// token, the link token on the memory service). Plus what the attacks need to
// check their effect: the memory service's state read with the ops token, the
// children's RSS, /healthz latency and raw sockets.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locomem/modes.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "service_launch.h"

namespace locomem::testing {

inline constexpr char kSiteAToken[] = "site-a-gateway-token-0123456789abcdef";
inline constexpr char kSiteBGatewayToken[] = "site-b-gateway-token-0123456789abcdef";
inline constexpr char kOpsToken[] = "ops-admin-token-0123456789abcdef";
inline constexpr char kLinkToken[] = "memory-link-token-0123456789abcdef";

/// The principals of the token file, for tables of attacks.
enum class Caller { kAnonymous, kSiteA, kSiteB, kOps };
const char* TokenOf(Caller caller);
const char* CallerName(Caller caller);

struct DeploymentOptions {
  std::string server_yaml;             ///< keys of the prediction's `server:` mapping, "key: value" per line
  std::string prediction_yaml;         ///< appended to the prediction config (other sections)
  std::string prediction_memory_yaml;  ///< keys of the prediction's `memory:` mapping, "key: value" per line
  std::string memory_yaml;             ///< appended to the memory config
  std::map<std::string, std::string> prediction_env;
  bool tls = false;  ///< TLS on both prediction ports (test certificates)
};

/// One memory + prediction pair; both are stopped on destruction.
class Deployment {
 public:
  /// Starts both binaries; nullptr (with a test failure) when one does not come up.
  static std::unique_ptr<Deployment> Start(const DeploymentOptions& options = {});

  Service& prediction() { return *prediction_; }
  Service& memory() { return *memory_; }
  [[nodiscard]] const security::TlsClientConfig& tls() const { return tls_; }

  // --- Prediction API ---
  /// A live event: timestamp = now + `offset` seconds, namespace as given ("" = server default).
  static v1::PredictRequest Event(const std::string& session, const std::string& ns,
                                  const std::string& event_id = "", double offset = 0.0,
                                  Mode mode = Mode::kLevelGround);
  grpc::Status Predict(Caller caller, const v1::PredictRequest& request, v1::PredictResult* out = nullptr);
  grpc::Status Feedback(Caller caller, const v1::FeedbackRequest& request);
  /// REST call with the caller's token; body sent with `content_type` when non-empty.
  httplib::Result Rest(Caller caller, const std::string& method, const std::string& path,
                       const std::string& body = "", const std::string& content_type = "application/json");

  // --- What memory holds (read with the ops token on the memory service) ---
  struct StmView {
    int entries = 0;
    double newest = 0.0;
  };
  /// Sessions with their entry counts.
  std::map<std::string, StmView> StmSessions();
  /// The LTM event, or nullopt when there is none with this id.
  std::optional<v1::LtmEvent> LtmEvent(const std::string& id);
  /// Events per namespace.
  std::map<std::string, long long> LtmCounts();
  /// RunMaintenance as the periodic maintenance does it (as_of unset, all namespaces).
  v1::RunMaintenanceResponse Maintain();
  std::unique_ptr<v1::MemoryService::Stub> MemoryStub();

  // --- The processes ---
  /// VmRSS / VmHWM of the prediction child in KiB (-1 when unreadable).
  long PredictionRssKb() const;
  long PredictionHwmKb() const;
  /// GET /healthz on a fresh connection with a 5 s timeout: milliseconds, or
  /// -1 when it failed or did not answer 200.
  double HealthzMs(const std::string& source_address = "") const;
  /// GET /metrics with the ops token: the value of the sample `name` (with its
  /// labels, e.g. `locomem_sessions{table="pipeline"}`), nullopt when absent.
  std::optional<double> Metric(const std::string& sample);

 private:
  Deployment() = default;
  std::unique_ptr<Service> memory_;
  std::unique_ptr<Service> prediction_;
  std::shared_ptr<grpc::Channel> prediction_channel_;
  std::shared_ptr<grpc::Channel> memory_channel_;
  security::TlsClientConfig tls_;
};

/// A 96x96 JPEG grid (nine 32x32 frames, the smallest accepted) of `mode`.
std::string SmallGridJpeg(Mode mode = Mode::kLevelGround);
/// Deployment::Event with SmallGridJpeg() (rendered once per process).
v1::PredictRequest SmallEvent(const std::string& session, const std::string& ns, double offset = 0.0);
/// Sends `requests` as `caller` on one StreamPredict (from a writer thread,
/// so that results are read meanwhile) and returns every result read.
std::vector<v1::PredictResult> StreamEvents(Deployment& d, Caller caller,
                                            const std::vector<v1::PredictRequest>& requests);
/// The result's timing of `stage` in milliseconds; -1 when it has none.
double StageMs(const v1::PredictResult& result, const std::string& stage);

/// Wall-clock Unix seconds.
double UnixNow();
/// VmRSS / VmHWM (or another `Key:` of /proc/<pid>/status) in KiB; -1 when unreadable.
long ProcStatusKb(int pid, const std::string& key);

/// A plain TCP connection to 127.0.0.1:`port`, optionally from a given local
/// loopback address (e.g. "127.0.0.2", so that attackers and the health probe
/// count as different client addresses). -1 on failure.
int ConnectLoopback(int port, const std::string& source_address = "");
/// Sends all of `data` (false when the peer closed or reset).
bool SendAll(int fd, const std::string& data);
/// Reads what arrives within `timeout` (until the peer closes or the time is up).
std::string ReadFor(int fd, std::chrono::milliseconds timeout);
/// The HTTP status of a raw response ("HTTP/1.1 413 ..." -> 413), -1 when none.
int HttpStatusOf(const std::string& raw_response);

/// A deployment whose clarity threshold refines every event: the refinement's
/// LTM query runs (and would reinforce its hits), and results carry retrieved
/// memories.
class EveryEventRefined : public ::testing::Test {
 protected:
  void SetUp() override {
    DeploymentOptions o;
    o.prediction_yaml = "agent:\n  threshold: {base: 0.99, step: 0, max: 0.99}\n";
    d_ = Deployment::Start(o);
    ASSERT_TRUE(d_);
  }
  std::unique_ptr<Deployment> d_;
};

}  // namespace locomem::testing
