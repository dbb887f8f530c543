// Memory-service faults seen through the prediction service (both real
// binaries, remote memory on loopback):
//  - locomem-memory SIGSTOP'd (slower than any deadline): Predict still
//    answers, degraded, within its deadline; after SIGCONT memory use
//    resumes by itself;
//  - kill -9 of locomem-memory during a sustained stream of Predicts, then a
//    restart on the same file: every Predict answers (degraded while memory is
//    down), memory use resumes, and every event whose result acknowledged the
//    LTM store (not degraded, STM+LTM) is in the memory service's LTM.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include "fault_util.h"
#include "services/prediction_test_util.h"
#include "support/ports.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

/// A prediction service using a memory service on `memory_port`, with a
/// short memory timeout and fast reachability probes.
std::unique_ptr<PredictionServer> StartPrediction(const std::string& dir, int memory_port) {
  WriteTextFile(dir + "/prediction.yaml", "memory:\n  call_timeout_ms: 1000\n  probe_interval_ms: 200\n");
  PredictionServer::Options o;
  o.memory = LoopbackAddress(memory_port);
  o.extra_args = {"--config", dir + "/prediction.yaml"};
  return PredictionServer::Start(o);
}

/// Predict with a client deadline; the status and the result.
std::pair<grpc::Status, v1::PredictResult> Predict(v1::PredictionService::Stub& stub,
                                                   const std::string& session, double t, double deadline_s) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(deadline_s));
  v1::PredictResult res;
  const auto s = stub.Predict(&ctx, MakeRequest(session, t, "I'm walking forward", Mode::kLevelGround), &res);
  return {s, res};
}

/// True when the result says its event was stored in LTM.
bool AcknowledgedStore(const v1::PredictResult& r) {
  return !r.degraded() && r.condition() == v1::STM_LTM && !r.has_error();
}

TEST(MemoryFaults, StoppedMemoryDegradesWithinTheDeadlineAndRecoversAfterSigcont) {
  const std::string dir = MakeTempDir("locomem-rel-stop");
  const int port = PickFreePort();
  auto memory = StartMemoryProcess(MemoryOptions(port, dir + "/memory.db", dir + "/memory.log"));
  ASSERT_NE(memory, nullptr);
  auto server = StartPrediction(dir, port);
  ASSERT_NE(server, nullptr);
  auto stub = server->Stub();
  double t = 1;
  auto [s0, r0] = Predict(*stub, "stop-1", t++, 30);
  ASSERT_TRUE(s0.ok()) << s0.error_message();
  EXPECT_FALSE(r0.degraded()) << r0.fallback_reason();

  ASSERT_TRUE(memory->Signal(SIGSTOP));
  ContinueOnExit resume(memory.get());
  // Every Predict answers OK within its 8 s deadline (the memory timeout is
  // 1 s); the first ones find out that memory is gone, then all degrade.
  v1::PredictResult degraded;
  ASSERT_TRUE(WaitUntil(
      [&] {
        auto [s, r] = Predict(*stub, "stop-1", t++, 8);
        EXPECT_TRUE(s.ok()) << grpc::StatusCode(s.error_code()) << " " << s.error_message();
        degraded = r;
        return s.ok() && r.degraded();
      },
      60s));
  EXPECT_NE(degraded.fallback_reason().find("memory"), std::string::npos) << degraded.fallback_reason();
  auto [s1, r1] = Predict(*stub, "stop-1", t++, 8);
  ASSERT_TRUE(s1.ok()) << s1.error_message();
  EXPECT_TRUE(r1.degraded());
  EXPECT_EQ(MetricSample(FetchMetrics(server->http_port()), "locomem_memory_reachable"), 0.0);

  ASSERT_TRUE(memory->Signal(SIGCONT));
  v1::PredictResult back;
  ASSERT_TRUE(WaitUntil(
      [&] {
        auto [s, r] = Predict(*stub, "stop-1", t++, 8);
        back = r;
        return s.ok() && !r.degraded();
      },
      60s))
      << server->process().Log();
  EXPECT_EQ(back.condition(), v1::STM_LTM);
  EXPECT_EQ(MetricSample(FetchMetrics(server->http_port()), "locomem_memory_reachable"), 1.0);
}

TEST(MemoryFaults, KillNineDuringAPredictStreamLosesNoAcknowledgedLtmEvent) {
  const std::string dir = MakeTempDir("locomem-rel-kill");
  const int port = PickFreePort();
  const MemoryProcessOptions mo = MemoryOptions(port, dir + "/memory.db", dir + "/memory.log");
  auto memory = StartMemoryProcess(mo);
  ASSERT_NE(memory, nullptr);
  auto server = StartPrediction(dir, port);
  ASSERT_NE(server, nullptr);

  std::mutex mu;
  std::vector<std::string> acked;
  std::atomic<int> answered{0}, degraded{0}, acked_after_restart{0};
  std::map<int, int> errors;  // gRPC code -> count
  std::atomic<bool> restarted{false}, stop{false};
  std::vector<std::thread> clients;
  for (int c = 0; c < 2; ++c) {
    clients.emplace_back([&, c] {
      auto stub = server->Stub();
      const std::string session = "kill-" + std::to_string(c);
      for (int i = 1; !stop && i < 2000; ++i) {
        auto [s, r] = Predict(*stub, session, i, 20);
        std::lock_guard lock(mu);
        if (!s.ok()) {
          ++errors[s.error_code()];
          continue;
        }
        ++answered;
        if (r.degraded()) ++degraded;
        if (AcknowledgedStore(r)) {
          acked.push_back(r.event_id());
          if (restarted) ++acked_after_restart;
        }
      }
    });
  }
  auto count_acked = [&] {
    std::lock_guard lock(mu);
    return acked.size();
  };
  ASSERT_TRUE(WaitUntil([&] { return count_acked() >= 10; }, 120s));
  memory->Kill();  // SIGKILL mid-stream
  ASSERT_TRUE(WaitUntil([&] { return degraded >= 4; }, 120s));
  memory = StartMemoryProcess(mo);  // same port, same file
  ASSERT_NE(memory, nullptr);
  restarted = true;
  const bool recovered = WaitUntil([&] { return acked_after_restart >= 6; }, 120s);
  stop = true;
  for (auto& th : clients) th.join();
  ASSERT_TRUE(recovered) << server->process().Log();

  {
    std::lock_guard lock(mu);
    EXPECT_TRUE(errors.empty()) << errors.size() << " kind(s) of error, first code " << errors.begin()->first;
  }
  // Every acknowledged event is in LTM after the restart.
  auto mem = MemoryStub(port);
  int missing = 0;
  for (const std::string& id : acked) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::GetLtmEventRequest req;
    req.set_id(id);
    v1::GetLtmEventResponse res;
    const auto s = mem->GetLtmEvent(&ctx, req, &res);
    if (!s.ok() || res.event().id() != id) {
      ++missing;
      ADD_FAILURE() << "acknowledged event " << id << " is not in LTM: " << s.error_message();
    }
  }
  EXPECT_EQ(missing, 0);
  std::printf("[ figures ] %d answered, %d degraded, %zu acknowledged LTM stores, %d missing after kill -9\n",
              answered.load(), degraded.load(), acked.size(), missing);
}

}  // namespace
}  // namespace locomem::testing
