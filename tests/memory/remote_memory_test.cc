// RemoteMemory (services/common) against the real locomem-memory: the
// MemoryBackend contract over gRPC, deadlines and reachability.
#include "locomem/service/remote_memory.h"

#include <gtest/gtest.h>

#include "memory_server.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

TEST(RemoteMemoryTest, ImplementsTheBackendOverTheRealService) {
  TempDir dir;
  MemoryServer::Options o;
  o.db = dir.File("memory.db");
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;
  service::RemoteMemoryOptions options;
  options.target = server->address();
  options.default_timeout = std::chrono::seconds(10);
  service::RemoteMemory remote(options);
  EXPECT_TRUE(remote.Reachable());

  ASSERT_TRUE(remote.AppendStm("w", MakeEntry(1.0, Mode::kStairAscension)).ok());
  ASSERT_TRUE(remote.AppendStm("w", MakeEntry(2.0, Mode::kStandingUp)).ok());
  EXPECT_EQ(remote.AppendStm("w", MakeEntry(0.5)).code(), StatusCode::kFailedPrecondition);
  auto ctx = remote.GetStmContext("w", std::nullopt);
  ASSERT_TRUE(ctx.ok()) << ctx.status().ToString();
  ASSERT_EQ(ctx->entries.size(), 2U);
  EXPECT_EQ(ctx->entries[0].mode, Mode::kStandingUp);
  EXPECT_EQ(ctx->lines[1],
            "At 1.000s: Stair Ascension in a construction environment, interacting with a ladder");
  auto past = remote.GetStmContext("w", 1.5);
  ASSERT_TRUE(past.ok());
  EXPECT_EQ(past->entries.size(), 1U);
  ASSERT_TRUE(past->newest_timestamp.has_value());  // the session's newest, over the wire
  EXPECT_DOUBLE_EQ(*past->newest_timestamp, 2.0);
  auto sessions = remote.ListSessions();
  ASSERT_TRUE(sessions.ok());
  ASSERT_EQ(sessions->size(), 1U);
  EXPECT_EQ((*sessions)[0].entries, 2);
  EXPECT_EQ(remote.ClearSession("w").value(), true);
  EXPECT_EQ(remote.ClearSession("w").value(), false);

  LtmEvent e = MakeEvent("site", Axis(8, 0), Axis(8, 1), Mode::kLowSpace, 10.0);
  auto id = remote.AddLtmEvent(e);
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  auto ids = remote.AddLtmEvents(
      {MakeEvent("site", Axis(8, 2), Axis(8, 3)), MakeEvent("site", Axis(8, 4), Axis(8, 5))});
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(ids->size(), 2U);
  EXPECT_EQ(remote.AddLtmEvent(MakeEvent("site", Axis(4, 0), Axis(4, 1))).status().code(),
            StatusCode::kInvalidArgument);

  LtmQuery q;
  q.ns = "site";
  q.text_embedding = Axis(8, 0);
  q.image_embedding = Axis(8, 1);
  q.discrepancy = 0.5;
  auto hits = remote.QueryLtm(q);
  ASSERT_TRUE(hits.ok()) << hits.status().ToString();
  ASSERT_EQ(hits->size(), 3U);
  EXPECT_EQ((*hits)[0].event.id, *id);
  EXPECT_EQ((*hits)[0].event.category, LtmCategory::kSafetyCritical);
  EXPECT_NEAR((*hits)[0].similarity, 1.0, 1e-6);

  auto labelled = remote.LabelLtmEvent(*id, Mode::kSittingDown);
  ASSERT_TRUE(labelled.ok());
  EXPECT_EQ(labelled->confirmed_mode, Mode::kSittingDown);
  auto got = remote.GetLtmEvent(*id);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->text_embedding, Axis(8, 0));
  EXPECT_EQ(got->access_count, 1);
  auto report = remote.RunMaintenance(10.0 + 86400.0, "site");
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->decayed, 3);
  auto stats = remote.GetLtmStats("");
  ASSERT_TRUE(stats.ok());
  ASSERT_EQ(stats->size(), 1U);
  EXPECT_EQ((*stats)[0].events, 3);
  EXPECT_EQ((*stats)[0].labelled, 1);
  ASSERT_TRUE(remote.DeleteLtmEvent(*id).ok());
  EXPECT_EQ(remote.DeleteLtmEvent(*id).code(), StatusCode::kNotFound);

  CallOptions expired;
  expired.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
  EXPECT_EQ(remote.ListSessions(expired).status().code(), StatusCode::kDeadlineExceeded);

  EXPECT_EQ(server->process().Terminate(), 0);
  EXPECT_FALSE(remote.Reachable());
  auto down = remote.ListSessions();
  ASSERT_FALSE(down.ok());
  EXPECT_EQ(down.status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace locomem::memory::testing
