// One locomem-prediction over two real locomem-memory replicas
// (`--memory ipv4:A,B`: round_robin with health checks, remote_memory.h).
// The replicas share their LTM in one PostgreSQL database (`ltm.store:
// postgres`; one SQLite file cannot be opened by two processes); each keeps
// its own STM (so a session's STM entries land on whichever replica each
// call picked: only what holds with per-replica STM is asserted). Calls spread over both replicas, and after
// kill -9 of one the predictions keep being answered, by the survivor.
#include <gtest/gtest.h>
#include <signal.h>

#include <memory>
#include <sstream>
#include <string>

#include "locomem/v1/memory.grpc.pb.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "service_launch.h"
#include "support/ports.h"
#include "support/postgres_server.h"

namespace locomem::testing {
namespace {

class PredictionOverMemoryReplicas : public PostgresTest {
 protected:
  std::unique_ptr<Service> StartReplica(const std::string& dsn, int* metrics_port) {
    Launch l;
    l.config_yaml = "ltm:\n  store: postgres\n  postgres:\n    max_lag_seconds: 5\n";
    l.env["LOCOMEM_PG_DSN"] = dsn;
    *metrics_port = PickFreePort();
    l.args = {"--metrics-listen", LoopbackAddress(*metrics_port)};
    return StartMemoryService(l);
  }

  // A metric of a replica's /metrics summed over its labels (`name{...} v` or `name v`).
  static double Metric(int metrics_port, const std::string& name) {
    httplib::Client c("127.0.0.1", metrics_port);
    c.set_read_timeout(std::chrono::seconds(10));
    auto res = c.Get("/metrics");
    EXPECT_TRUE(res && res->status == 200);
    if (!res) return -1;
    double sum = 0;
    std::istringstream lines(res->body);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind(name + "{", 0) == 0 || line.rfind(name + " ", 0) == 0)
        sum += std::stod(line.substr(line.rfind(' ') + 1));
    return sum;
  }
  // The MemoryService calls a replica served.
  static double Served(int metrics_port) { return Metric(metrics_port, "locomem_memory_requests_total"); }

  // The STM sessions a replica holds (each replica has its own STM).
  static int Sessions(const Service& replica) {
    auto stub = v1::MemoryService::NewStub(replica.Channel({}));
    auto ctx = CallContext("");
    v1::ListSessionsRequest req;
    v1::ListSessionsResponse resp;
    const grpc::Status s = stub->ListSessions(ctx.get(), req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.sessions_size();
  }
};

TEST_F(PredictionOverMemoryReplicas, CallsSpreadOverBothAndKill9OfOneKeepsPredictionsAnswered) {
  const std::string dsn = FreshDatabase();
  int a_metrics = 0;
  int b_metrics = 0;
  auto a = StartReplica(dsn, &a_metrics);
  auto b = StartReplica(dsn, &b_metrics);
  ASSERT_TRUE(a && b);
  Launch pl;
  pl.memory = "ipv4:" + a->grpc_address() + "," + b->grpc_address();
  auto prediction = StartPredictionService(pl);
  ASSERT_TRUE(prediction);
  EXPECT_NE(prediction->Log().find("round_robin"), std::string::npos) << prediction->Log();
  auto stub = v1::PredictionService::NewStub(prediction->Channel({}));

  auto predict = [&](const std::string& session, double t, v1::PredictResult* out) {
    auto ctx = CallContext("");
    const grpc::Status s = stub->Predict(ctx.get(), PredictRequestFor(session, t, Mode::kLevelGround), out);
    return s;
  };
  // round_robin picks a replica per memory call (a prediction makes several).
  const double a0 = Served(a_metrics);
  const double b0 = Served(b_metrics);
  for (int i = 0; i < 8; ++i) {
    v1::PredictResult r;
    const grpc::Status s = predict("spread-" + std::to_string(i), 1.0, &r);
    ASSERT_TRUE(s.ok()) << s.error_message() << "\n" << prediction->Log();
  }
  EXPECT_GT(Served(a_metrics), a0) << "no memory call reached replica A";
  EXPECT_GT(Served(b_metrics), b0) << "no memory call reached replica B";
  const int on_b = Sessions(*b);
  // Both follow the shared LTM: the same change-log sequence once caught up, not lagging.
  EXPECT_TRUE(WaitUntil(
      [&] {
        const double sa = Metric(a_metrics, "locomem_memory_ltm_applied_sequence");
        return sa > 0 && sa == Metric(b_metrics, "locomem_memory_ltm_applied_sequence");
      },
      std::chrono::seconds(30)))
      << Metric(a_metrics, "locomem_memory_ltm_applied_sequence") << " vs "
      << Metric(b_metrics, "locomem_memory_ltm_applied_sequence");
  EXPECT_EQ(Metric(a_metrics, "locomem_memory_ltm_lagging"), 0);
  EXPECT_LT(Metric(b_metrics, "locomem_memory_ltm_follow_lag_seconds"), 5);

  a->process->Kill();  // SIGKILL: no goodbye to the channel
  // Every prediction is answered (degraded ones too) while the channel drops
  // A; then the memory link is back on B alone and answers are not degraded.
  int answered = 0;
  int not_degraded = 0;
  double t = 2.0;
  const bool recovered = WaitUntil(
      [&] {
        v1::PredictResult r;
        const grpc::Status s = predict("after-kill", t, &r);
        t += 1.0;
        EXPECT_TRUE(s.ok()) << s.error_message();
        if (!s.ok()) return true;  // reported above; stop
        ++answered;
        not_degraded = r.degraded() ? 0 : not_degraded + 1;
        return not_degraded >= 5;
      },
      std::chrono::seconds(60));
  EXPECT_TRUE(recovered) << answered << " answers, the last ones degraded\n" << prediction->Log();
  EXPECT_TRUE(prediction->process->Running());
  EXPECT_GT(Sessions(*b), on_b);  // "after-kill" lives on the survivor
}

}  // namespace
}  // namespace locomem::testing
