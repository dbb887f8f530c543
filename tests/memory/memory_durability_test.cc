// Durability: every add the service acknowledged survives kill -9.
//
// A client thread adds events as fast as it can and records each id the
// service acknowledged; the test SIGKILLs the service mid-stream, restarts it
// on the same database and checks every acknowledged id is there.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "memory_server.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

v1::LtmEvent Event(std::mt19937& rng, const std::string& id) {
  v1::LtmEvent e;
  e.set_id(id);
  e.set_namespace_("site");
  for (float x : RandomVector(rng, 64)) e.add_text_embedding(x);
  for (float x : RandomVector(rng, 64)) e.add_image_embedding(x);
  e.set_mode(v1::VERTICAL_LADDER_DOWN_CLIMBING);
  e.mutable_scores()->set_importance(0.7);
  e.set_timestamp(1.0);
  return e;
}

void RunKillTest(const std::vector<std::string>& extra_args, int batch) {
  TempDir dir;
  MemoryServer::Options o;
  o.db = dir.File("memory.db");
  o.extra_args = extra_args;
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;

  std::mutex mu;
  std::vector<std::string> acked;
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};
  std::thread writer([&] {
    auto stub = server->Stub();
    std::mt19937 rng(1);
    for (int n = 0; !stop; ++n) {
      grpc::ClientContext ctx;
      SetDeadline(&ctx, 5.0);
      v1::AddLtmEventsRequest req;
      for (int b = 0; b < batch; ++b)
        *req.add_events() = Event(rng, "ev-" + std::to_string(n) + "-" + std::to_string(b));
      v1::AddLtmEventsResponse resp;
      if (stub->AddLtmEvents(&ctx, req, &resp).ok()) {
        std::lock_guard lock(mu);
        for (const auto& id : resp.ids()) acked.push_back(id);
      } else if (++failures > 3) {
        return;  // the server is gone
      }
    }
  });
  const bool enough = locomem::testing::WaitUntil(
      [&] {
        std::lock_guard lock(mu);
        return acked.size() >= 300;
      },
      std::chrono::seconds(120));
  server->process().Kill();  // SIGKILL while the writer is still adding
  stop = true;
  writer.join();
  ASSERT_TRUE(enough) << "the writer did not get 300 adds acknowledged";

  auto restarted = MemoryServer::Start(o, &error);
  ASSERT_NE(restarted, nullptr) << error;
  auto stub = restarted->Stub();
  std::size_t missing = 0;
  for (const auto& id : acked) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmEventRequest req;
    req.set_id(id);
    v1::GetLtmEventResponse resp;
    if (!stub->GetLtmEvent(&ctx, req, &resp).ok()) ++missing;
  }
  EXPECT_EQ(missing, 0U) << "of " << acked.size() << " acknowledged adds";
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::GetLtmStatsResponse stats;
  ASSERT_TRUE(stub->GetLtmStats(&ctx, v1::GetLtmStatsRequest(), &stats).ok());
  ASSERT_EQ(stats.namespaces_size(), 1);
  EXPECT_GE(stats.namespaces(0).events(), static_cast<std::int64_t>(acked.size()));
  std::printf("acknowledged before kill -9: %zu, stored after restart: %lld\n", acked.size(),
              static_cast<long long>(stats.namespaces(0).events()));
}

TEST(MemoryDurabilityTest, AcknowledgedSingleAddsSurviveKill9) {
  RunKillTest({}, 1);
}

TEST(MemoryDurabilityTest, AcknowledgedBatchesSurviveKill9WithHnsw) {
  RunKillTest({"--index", "hnsw"}, 10);
}

}  // namespace
}  // namespace locomem::memory::testing
