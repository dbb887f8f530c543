// locomem-prediction with a separate locomem-memory (both real binaries):
// health waits for memory, predictions degrade to NoMem while the memory
// service is down (metric counted), and memory use resumes when it returns.
#include <gtest/gtest.h>
#include <httplib.h>

#include "prediction_test_util.h"
#include "support/ports.h"

namespace locomem::testing {
namespace {

std::unique_ptr<ChildProcess> StartMemory(int port, const std::string& dir) {
  ChildProcess::Options o;
  o.path = BinaryPath("services/memory/locomem-memory");
  o.args = {"--listen", LoopbackAddress(port), "--db", dir + "/memory.db"};
  o.log_file = dir + "/memory.log";
  std::string error;
  auto p = ChildProcess::Start(o, &error);
  EXPECT_NE(p, nullptr) << error;
  return p;
}

v1::PredictResult PredictOk(PredictionServer& server, const std::string& session, double t) {
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  v1::PredictResult res;
  const auto s =
      stub->Predict(&ctx, MakeRequest(session, t, "I'm walking forward", Mode::kLevelGround), &res);
  EXPECT_TRUE(s.ok()) << s.error_message() << "\n" << server.process().Log();
  return res;
}

double MetricValue(const std::string& text, const std::string& name) {
  const auto pos = text.find("\n" + name + " ");
  if (pos == std::string::npos) return -1;
  return std::stod(text.substr(pos + name.size() + 2));
}

TEST(PredictionDegraded, HealthWaitsForMemoryAndPredictionsSurviveItsOutage) {
  const std::string dir = MakeTempDir("locomem-degraded");
  const int memory_port = PickFreePort();

  // 1. Memory not running yet: the prediction service starts NOT_SERVING but answers degraded.
  PredictionServer::Options opts;
  opts.memory = LoopbackAddress(memory_port);
  opts.wait_serving = false;
  opts.extra_args = {"--config", dir + "/fast-probe.yaml"};
  {
    std::FILE* f = std::fopen((dir + "/fast-probe.yaml").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("memory:\n  probe_interval_ms: 200\n  call_timeout_ms: 1000\n", f);
    std::fclose(f);
  }
  auto server = PredictionServer::Start(opts);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(HealthStatus(server->grpc_address()), "NOT_SERVING");
  httplib::Client http("127.0.0.1", server->http_port());
  http.set_read_timeout(60, 0);
  auto ready = http.Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  auto r0 = PredictOk(*server, "deg-1", 1);
  EXPECT_TRUE(r0.degraded());
  EXPECT_EQ(r0.condition(), v1::NO_MEM);

  // 2. Memory comes up: SERVING, predictions use memory.
  auto memory = StartMemory(memory_port, dir);
  ASSERT_NE(memory, nullptr);
  ASSERT_TRUE(
      WaitUntil([&] { return HealthStatus(server->grpc_address()) == "SERVING"; }, std::chrono::seconds(60)))
      << server->process().Log();
  auto r1 = PredictOk(*server, "deg-1", 2);
  EXPECT_FALSE(r1.degraded()) << r1.fallback_reason();
  EXPECT_EQ(r1.condition(), v1::STM_LTM);

  // 3. Memory killed: predictions continue degraded, and the metric counts them.
  memory->Kill();
  v1::PredictResult r2;
  ASSERT_TRUE(WaitUntil(
      [&] {
        r2 = PredictOk(*server, "deg-1", 3);
        return r2.degraded();
      },
      std::chrono::seconds(60)));
  EXPECT_TRUE(r2.degraded());
  EXPECT_FALSE(r2.fallback_reason().empty());
  auto metrics = http.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_GE(MetricValue(metrics->body, "locomem_degraded_predictions_total"), 2.0);
  EXPECT_EQ(MetricValue(metrics->body, "locomem_memory_reachable"), 0.0);
  // Still serving (degraded), not withdrawn.
  auto ready2 = http.Get("/readyz");
  ASSERT_TRUE(ready2);
  EXPECT_NE(ready2->body.find("degraded"), std::string::npos) << ready2->body;

  // 4. Memory back on the same port and file: memory use resumes by itself.
  memory = StartMemory(memory_port, dir);
  ASSERT_NE(memory, nullptr);
  double t = 4;
  v1::PredictResult r3;
  ASSERT_TRUE(WaitUntil(
      [&] {
        r3 = PredictOk(*server, "deg-1", t++);
        return !r3.degraded();
      },
      std::chrono::seconds(60)))
      << server->process().Log();
  EXPECT_EQ(r3.condition(), v1::STM_LTM);
  // The event stored before the outage is still in LTM (durable memory service).
  auto stub = server->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(10));
  v1::FeedbackRequest fb;
  fb.set_event_id(r1.event_id());
  fb.set_confirmed_mode(v1::LEVEL_GROUND_NAVIGATION);
  v1::FeedbackResponse out;
  const auto s = stub->SubmitFeedback(&ctx, fb, &out);
  EXPECT_TRUE(s.ok()) << s.error_message();
  memory->Terminate();
}

}  // namespace
}  // namespace locomem::testing
