// Durability: every add the service acknowledged survives kill -9.
//
// A client thread adds events as fast as it can and records each id the
// service acknowledged; the test SIGKILLs the service mid-stream, restarts it
// on the same database and checks every acknowledged id is there.
#include <gtest/gtest.h>

#include "memory_server.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

void RunKillTest(const std::vector<std::string>& extra_args, int batch) {
  TempDir dir;
  MemoryServer::Options o;
  o.db = dir.File("memory.db");
  o.extra_args = extra_args;
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;

  AckedWriters writers(*server, 1, batch, SiteEvent);
  const bool enough = writers.WaitFor(300);
  server->process().Kill();  // SIGKILL while the writer is still adding
  writers.Stop();
  ASSERT_TRUE(enough) << "the writer did not get 300 adds acknowledged";
  const auto acked = writers.ids();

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
