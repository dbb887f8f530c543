// Two locomem-memory processes over one PostgreSQL database (the real
// binary, `ltm.store: postgres`, DSN from LOCOMEM_PG_DSN): a write on one is
// served by the other, and kill -9 of one under four concurrent writers
// loses no acknowledged event while the other keeps serving.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "memory_server.h"
#include "support/postgres_server.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

bool Has(MemoryServer& server, const std::string& id) {
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::GetLtmEventRequest req;
  req.set_id(id);
  v1::GetLtmEventResponse resp;
  return stub->GetLtmEvent(&ctx, req, &resp).ok();
}

class MemoryReplicas : public locomem::testing::PostgresTest {
 protected:
  std::unique_ptr<MemoryServer> StartReplica(const std::string& dsn, const std::string& name,
                                             double max_lag_seconds = 5.0) {
    const std::string config = dir_.File(name + ".yaml");
    std::ofstream(config) << "ltm:\n  store: postgres\n  index: hnsw\n  postgres:\n    max_lag_seconds: "
                          << max_lag_seconds << "\n";
    MemoryServer::Options o;
    o.db = dir_.File(name + ".unused.db");
    o.extra_args = {"--config", config};
    o.env["LOCOMEM_PG_DSN"] = dsn;
    std::string error;
    auto server = MemoryServer::Start(o, &error);
    EXPECT_NE(server, nullptr) << error;
    return server;
  }
  TempDir dir_;
};

TEST_F(MemoryReplicas, AWriteOnOneIsServedByTheOtherAndKill9LosesNothingAcknowledged) {
  // LOCOMEM_KILL_CYCLES (default 1) repeats the kill: docs/DEPLOYMENT.md
  // reports 20 cycles measured this way.
  const char* cycles_env = std::getenv("LOCOMEM_KILL_CYCLES");
  const int cycles = cycles_env != nullptr ? std::max(1, std::atoi(cycles_env)) : 1;
  const std::string dsn = FreshDatabase();
  auto b = StartReplica(dsn, "b");
  ASSERT_TRUE(b != nullptr);
  auto missing_on = [&](MemoryServer& server, const std::vector<std::string>& ids) {
    std::size_t missing = 0;
    for (const auto& id : ids) missing += Has(server, id) ? 0 : 1;
    return missing;
  };
  std::vector<std::string> all_acked;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    auto a = StartReplica(dsn, "a" + std::to_string(cycle));
    ASSERT_TRUE(a != nullptr);
    AckedWriters writers(*a, 4, 1, SiteEvent, "c" + std::to_string(cycle) + "-");
    const bool enough = writers.WaitFor(200);
    a->process().Kill();  // SIGKILL while the writers are adding
    writers.Stop();
    ASSERT_TRUE(enough) << "the writers did not get 200 adds acknowledged in cycle " << cycle;
    const auto acked = writers.ids();
    all_acked.insert(all_acked.end(), acked.begin(), acked.end());
    // B keeps serving and, once caught up, has every acknowledged event.
    EXPECT_TRUE(
        locomem::testing::WaitUntil([&] { return missing_on(*b, acked) == 0; }, std::chrono::seconds(60)))
        << missing_on(*b, acked) << " of " << acked.size() << " acknowledged adds missing on B in cycle "
        << cycle;
  }
  std::printf("kill cycles: %d, acknowledged adds: %zu, missing on the surviving replica: %zu\n", cycles,
              all_acked.size(), missing_on(*b, all_acked));

  // A replica started afterwards builds its index from PostgreSQL and serves them too.
  auto again = StartReplica(dsn, "late");
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(missing_on(*again, all_acked), 0U);
}

TEST_F(MemoryReplicas, AReplicaThatCannotCatchUpIsNotServingUntilItHasCaughtUp) {
  const std::string dsn = FreshDatabase();
  auto replica = StartReplica(dsn, "lagging", 1.0);
  ASSERT_NE(replica, nullptr);
  std::string error;
  ASSERT_TRUE(server().Halt(&error)) << error;
  const bool not_serving = locomem::testing::WaitUntil(
      [&] {
        return !locomem::testing::WaitForGrpcServing(replica->address(), std::chrono::milliseconds(200));
      },
      std::chrono::seconds(60));
  ASSERT_TRUE(server().Resume(&error)) << error;
  EXPECT_TRUE(not_serving) << "still SERVING with PostgreSQL stopped";
  EXPECT_TRUE(replica->process().Running());
  EXPECT_TRUE(locomem::testing::WaitForGrpcServing(replica->address(), std::chrono::seconds(60)))
      << "not SERVING again after PostgreSQL came back";
}

}  // namespace
}  // namespace locomem::memory::testing
