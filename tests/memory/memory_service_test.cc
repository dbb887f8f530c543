// Integration: the real locomem-memory binary on a loopback port, driven
// through its gRPC API — every RPC, validation, namespaces, dimensions,
// persistence across restart, health, reflection, metrics, config errors.
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>

#include "grpc/health/v1/health.grpc.pb.h"
#include "memory_server.h"
#include "support/installed.h"
#include "support/ports.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

v1::LtmEvent ProtoEvent(const std::string& ns, int dim, int axis, v1::LocomotionMode mode, double t,
                        const std::string& id = "") {
  v1::LtmEvent e;
  e.set_id(id);
  e.set_namespace_(ns);
  for (float x : Axis(dim, axis)) e.add_text_embedding(x);
  for (float x : Axis(dim, axis + 1)) e.add_image_embedding(x);
  e.set_mode(mode);
  e.mutable_scores()->set_confidence(0.8);
  e.mutable_scores()->set_vagueness(0.1);
  e.mutable_scores()->set_discrepancy(0.2);
  e.mutable_scores()->set_importance(0.7);
  e.set_command("I'm going down");
  e.set_summary("descending stairs");
  e.set_timestamp(t);
  return e;
}

v1::QueryLtmRequest ProtoQuery(const std::string& ns, int dim, int axis) {
  v1::QueryLtmRequest q;
  q.set_namespace_(ns);
  for (float x : Axis(dim, axis)) q.add_text_embedding(x);
  for (float x : Axis(dim, axis + 1)) q.add_image_embedding(x);
  q.set_discrepancy(0.3);
  return q;
}

class MemoryServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer(); }

  void StartServer(std::vector<std::string> extra = {}) {
    std::string error;
    MemoryServer::Options o;
    o.db = dir_.File("memory.db");
    o.extra_args = std::move(extra);
    server_ = MemoryServer::Start(o, &error);
    ASSERT_NE(server_, nullptr) << error;
    stub_ = server_->Stub();
  }

  void Restart(std::vector<std::string> extra = {}) {
    auto code = server_->process().Terminate();
    ASSERT_TRUE(code.has_value()) << "did not stop on SIGTERM";
    EXPECT_EQ(*code, 0) << server_->process().Log();
    StartServer(std::move(extra));
  }

  grpc::Status Append(const std::string& session, double t, v1::LocomotionMode mode, int* entries = nullptr) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AppendStmRequest req;
    req.set_session_id(session);
    req.mutable_entry()->set_timestamp(t);
    req.mutable_entry()->set_mode(mode);
    req.mutable_entry()->set_environment("construction");
    req.mutable_entry()->set_primary_object("staircase");
    v1::AppendStmResponse resp;
    grpc::Status s = stub_->AppendStm(&ctx, req, &resp);
    if (entries != nullptr) *entries = resp.entries();
    return s;
  }

  std::string Add(const v1::LtmEvent& e, grpc::Status* status = nullptr) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AddLtmEventRequest req;
    *req.mutable_event() = e;
    v1::AddLtmEventResponse resp;
    grpc::Status s = stub_->AddLtmEvent(&ctx, req, &resp);
    if (status != nullptr) *status = s;
    return resp.id();
  }

  v1::GetLtmStatsResponse Stats(const std::string& ns = "") {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmStatsRequest req;
    req.set_namespace_(ns);
    v1::GetLtmStatsResponse resp;
    EXPECT_TRUE(stub_->GetLtmStats(&ctx, req, &resp).ok());
    return resp;
  }

  TempDir dir_;
  std::unique_ptr<MemoryServer> server_;
  std::unique_ptr<v1::MemoryService::Stub> stub_;
};

TEST_F(MemoryServiceTest, StmRpcs) {
  int entries = 0;
  ASSERT_TRUE(Append("w1", 1.0, v1::LEVEL_GROUND_NAVIGATION, &entries).ok());
  EXPECT_EQ(entries, 1);
  ASSERT_TRUE(Append("w1", 2.0, v1::STAIR_DESCENSION, &entries).ok());
  EXPECT_EQ(entries, 2);
  ASSERT_TRUE(Append("w1", 60.0, v1::STANDING_UP, &entries).ok());
  EXPECT_EQ(entries, 1);  // 1.0 and 2.0 fell out of the 45 s window
  ASSERT_TRUE(Append("w2", 5.0, v1::SITTING_DOWN).ok());

  grpc::Status back = Append("w1", 59.0, v1::STANDING_UP);
  EXPECT_EQ(back.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(back.error_message().find("backwards"), std::string::npos) << back.error_message();
  EXPECT_EQ(Append("", 1.0, v1::STANDING_UP).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Append("w1", 70.0, v1::LOCOMOTION_MODE_UNSPECIFIED).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AppendStmRequest req;
    req.set_session_id("w1");
    v1::AppendStmResponse resp;
    EXPECT_EQ(stub_->AppendStm(&ctx, req, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  auto get_stm = [this](const std::string& session, std::optional<double> as_of) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetStmContextRequest req;
    req.set_session_id(session);
    if (as_of) req.set_as_of(*as_of);
    v1::GetStmContextResponse resp;
    EXPECT_TRUE(stub_->GetStmContext(&ctx, req, &resp).ok());
    return resp;
  };
  {
    const auto resp = get_stm("w1", std::nullopt);
    ASSERT_EQ(resp.entries_size(), 1);
    EXPECT_EQ(resp.entries(0).mode(), v1::STANDING_UP);
    ASSERT_EQ(resp.lines_size(), 1);
    EXPECT_EQ(resp.lines(0),
              "At 60.000s: Standing Up in a construction environment, interacting with a staircase");
    ASSERT_TRUE(resp.has_newest());
    EXPECT_DOUBLE_EQ(resp.newest_timestamp(), 60.0);
  }
  {
    // As of an earlier time: the window then, and still the session's newest.
    const auto resp = get_stm("w1", 30.0);
    EXPECT_EQ(resp.entries_size(), 0);
    ASSERT_TRUE(resp.has_newest());
    EXPECT_DOUBLE_EQ(resp.newest_timestamp(), 60.0);
  }
  EXPECT_FALSE(get_stm("nobody", std::nullopt).has_newest());
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::ListSessionsResponse resp;
    ASSERT_TRUE(stub_->ListSessions(&ctx, v1::ListSessionsRequest(), &resp).ok());
    ASSERT_EQ(resp.sessions_size(), 2);
    EXPECT_EQ(resp.sessions(0).session_id(), "w1");
    EXPECT_DOUBLE_EQ(resp.sessions(0).newest_timestamp(), 60.0);
  }
  for (bool expected : {true, false}) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::ClearSessionRequest req;
    req.set_session_id("w2");
    v1::ClearSessionResponse resp;
    ASSERT_TRUE(stub_->ClearSession(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.existed(), expected);
  }
}

TEST_F(MemoryServiceTest, LtmRpcs) {
  const std::string id = Add(ProtoEvent("site", 8, 0, v1::STAIR_DESCENSION, 100.0, "ev-a"));
  EXPECT_EQ(id, "ev-a");
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AddLtmEventsRequest req;
    *req.add_events() = ProtoEvent("site", 8, 2, v1::LEVEL_GROUND_NAVIGATION, 101.0);
    *req.add_events() = ProtoEvent("site", 8, 4, v1::SITTING_DOWN, 102.0);
    v1::AddLtmEventsResponse resp;
    ASSERT_TRUE(stub_->AddLtmEvents(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.ids_size(), 2);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::QueryLtmResponse resp;
    ASSERT_TRUE(stub_->QueryLtm(&ctx, ProtoQuery("site", 8, 0), &resp).ok());
    ASSERT_EQ(resp.hits_size(), 3);
    EXPECT_EQ(resp.hits(0).event().id(), "ev-a");
    EXPECT_NEAR(resp.hits(0).text_similarity(), 1.0, 1e-6);
    EXPECT_NEAR(resp.hits(0).image_similarity(), 1.0, 1e-6);
    EXPECT_EQ(resp.hits(0).event().access_count(), 1);
    EXPECT_EQ(resp.hits(0).event().text_embedding_size(), 0);
    EXPECT_GT(resp.hits(0).composite(), resp.hits(1).composite());
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmEventRequest req;
    req.set_id("ev-a");
    v1::GetLtmEventResponse resp;
    ASSERT_TRUE(stub_->GetLtmEvent(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.event().text_embedding_size(), 8);
    EXPECT_EQ(resp.event().category(), v1::SAFETY_CRITICAL);
    EXPECT_EQ(resp.event().summary(), "descending stairs");
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::LabelLtmEventRequest req;
    req.set_id("ev-a");
    req.set_confirmed_mode(v1::STAIR_ASCENSION);
    v1::LabelLtmEventResponse resp;
    ASSERT_TRUE(stub_->LabelLtmEvent(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.event().confirmed_mode(), v1::STAIR_ASCENSION);
    EXPECT_EQ(resp.event().category(), v1::ROUTINE);
  }
  auto stats = Stats();
  EXPECT_EQ(stats.index_kind(), "exact");
  ASSERT_EQ(stats.namespaces_size(), 1);
  EXPECT_EQ(stats.namespaces(0).events(), 3);
  EXPECT_EQ(stats.namespaces(0).labelled(), 1);
  EXPECT_EQ(stats.namespaces(0).dimension(), 8);
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::RunMaintenanceRequest req;
    req.set_as_of(100.0 + 30 * 86400.0);
    v1::RunMaintenanceResponse resp;
    ASSERT_TRUE(stub_->RunMaintenance(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.decayed(), 3);
    EXPECT_EQ(resp.pruned(), 0);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::RunMaintenanceRequest req;
    req.set_as_of(100.0 + 30 * 86400.0);
    v1::RunMaintenanceResponse resp;
    ASSERT_TRUE(stub_->RunMaintenance(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.decayed(), 0);  // same instant: nothing changes
  }
  for (auto expected : {grpc::StatusCode::OK, grpc::StatusCode::NOT_FOUND}) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::DeleteLtmEventRequest req;
    req.set_id("ev-a");
    v1::DeleteLtmEventResponse resp;
    EXPECT_EQ(stub_->DeleteLtmEvent(&ctx, req, &resp).error_code(), expected);
  }
  EXPECT_EQ(Stats("site").namespaces(0).events(), 2);
}

/// A frame set of nine 4-value frames, each a unit vector along axis `axis + i`.
std::vector<float> FrameSet(int axis_offset) {
  std::vector<float> set(9 * 4, 0.0f);
  for (int f = 0; f < 9; ++f) set[static_cast<std::size_t>(f * 4 + (f + axis_offset) % 4)] = 1.0f;
  return set;
}

TEST_F(MemoryServiceTest, FrameSetsReRankImageCandidatesAndKeepTheirLabelSource) {
  // Two events with the same image embedding: only their frame sets tell them apart.
  v1::LtmEvent near = ProtoEvent("site", 8, 0, v1::STEPPING_OVER_BOX, 100.0, "ev-near");
  for (float x : FrameSet(1)) near.add_frame_set(x);
  near.set_label_source(v1::LABEL_SOURCE_SELF_LABELLED);
  v1::LtmEvent far = ProtoEvent("site", 8, 0, v1::LEVEL_GROUND_NAVIGATION, 101.0, "ev-far");
  std::vector<float> other(9 * 4, 0.0f);
  for (int f = 0; f < 9; ++f) other[static_cast<std::size_t>(f * 4)] = (f % 2 == 0) ? 1.0f : -1.0f;
  for (float x : other) far.add_frame_set(x);
  Add(near);
  Add(far);

  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::QueryLtmRequest q = ProtoQuery("site", 8, 0);
  q.set_discrepancy(1.0);
  q.set_no_reinforce(true);
  // The query's frames are the near event's in another order: set similarity 1.
  std::vector<float> shuffled = FrameSet(1);
  std::rotate(shuffled.begin(), shuffled.begin() + 8, shuffled.end());
  for (float x : shuffled) q.add_frame_set(x);
  v1::QueryLtmResponse resp;
  ASSERT_TRUE(stub_->QueryLtm(&ctx, q, &resp).ok());
  ASSERT_EQ(resp.hits_size(), 2);
  EXPECT_EQ(resp.hits(0).event().id(), "ev-near");
  EXPECT_NEAR(resp.hits(0).image_similarity(), 1.0, 0.01);
  EXPECT_LT(resp.hits(1).image_similarity(), 0.6);
  EXPECT_EQ(resp.hits(0).event().label_source(), v1::LABEL_SOURCE_SELF_LABELLED);
  EXPECT_EQ(resp.hits(0).event().frame_set_size(), 0);  // hits carry no vectors

  grpc::ClientContext get_ctx;
  SetDeadline(&get_ctx);
  v1::GetLtmEventRequest get;
  get.set_id("ev-near");
  v1::GetLtmEventResponse got;
  ASSERT_TRUE(stub_->GetLtmEvent(&get_ctx, get, &got).ok());
  EXPECT_EQ(got.event().frame_set_size(), 36);
  EXPECT_EQ(got.event().label_source(), v1::LABEL_SOURCE_SELF_LABELLED);

  // A frame set that is not nine frames is refused and stores nothing.
  v1::LtmEvent bad = ProtoEvent("site", 8, 2, v1::LEVEL_GROUND_NAVIGATION, 102.0, "ev-bad");
  for (int i = 0; i < 10; ++i) bad.add_frame_set(0.5f);
  grpc::ClientContext add_ctx;
  SetDeadline(&add_ctx);
  v1::AddLtmEventRequest add;
  *add.mutable_event() = bad;
  v1::AddLtmEventResponse added;
  const grpc::Status st = stub_->AddLtmEvent(&add_ctx, add, &added);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("frame_set"), std::string::npos) << st.error_message();

  // Both survive a restart.
  Restart();
  grpc::ClientContext again_ctx;
  SetDeadline(&again_ctx);
  v1::QueryLtmResponse again;
  ASSERT_TRUE(stub_->QueryLtm(&again_ctx, q, &again).ok());
  ASSERT_EQ(again.hits_size(), 2);
  EXPECT_EQ(again.hits(0).event().id(), "ev-near");
  EXPECT_NEAR(again.hits(0).image_similarity(), 1.0, 0.01);
}

TEST_F(MemoryServiceTest, BadInputIsRejectedAndChangesNothing) {
  Add(ProtoEvent("site", 8, 0, v1::STAIR_DESCENSION, 1.0));
  grpc::Status s;
  v1::LtmEvent wrong_dim = ProtoEvent("site", 16, 0, v1::STAIR_DESCENSION, 2.0);
  Add(wrong_dim, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("namespace 'site'"), std::string::npos) << s.error_message();
  v1::LtmEvent bad_score = ProtoEvent("site", 8, 0, v1::STAIR_DESCENSION, 2.0);
  bad_score.mutable_scores()->set_vagueness(-0.5);
  Add(bad_score, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::LtmEvent no_mode = ProtoEvent("site", 8, 0, v1::LOCOMOTION_MODE_UNSPECIFIED, 2.0);
  Add(no_mode, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::LtmEvent empty;
  Add(empty, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AddLtmEventsRequest req;
    *req.add_events() = ProtoEvent("site", 8, 1, v1::SITTING_DOWN, 3.0);
    *req.add_events() = wrong_dim;
    v1::AddLtmEventsResponse resp;
    EXPECT_EQ(stub_->AddLtmEvents(&ctx, req, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::QueryLtmResponse resp;
    EXPECT_EQ(stub_->QueryLtm(&ctx, ProtoQuery("site", 16, 0), &resp).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::QueryLtmRequest q = ProtoQuery("site", 8, 0);
    q.set_discrepancy(1.5);
    v1::QueryLtmResponse resp;
    EXPECT_EQ(stub_->QueryLtm(&ctx, q, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::QueryLtmRequest q = ProtoQuery("site", 8, 0);
    q.set_top_k(100000);
    v1::QueryLtmResponse resp;
    EXPECT_EQ(stub_->QueryLtm(&ctx, q, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::LabelLtmEventRequest req;
    req.set_id("whatever");
    v1::LabelLtmEventResponse resp;
    EXPECT_EQ(stub_->LabelLtmEvent(&ctx, req, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmEventRequest req;
    req.set_id("missing");
    v1::GetLtmEventResponse resp;
    EXPECT_EQ(stub_->GetLtmEvent(&ctx, req, &resp).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmStatsRequest req;
    req.set_namespace_("nowhere");
    v1::GetLtmStatsResponse resp;
    EXPECT_EQ(stub_->GetLtmStats(&ctx, req, &resp).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  auto stats = Stats();
  ASSERT_EQ(stats.namespaces_size(), 1);
  EXPECT_EQ(stats.namespaces(0).events(), 1);
  EXPECT_TRUE(server_->process().Running());
}

TEST_F(MemoryServiceTest, NamespacesAreIsolatedAndHaveTheirOwnDimension) {
  Add(ProtoEvent("site-a", 8, 0, v1::STAIR_DESCENSION, 1.0));
  Add(ProtoEvent("site-b", 4, 0, v1::STAIR_DESCENSION, 1.0));
  Add(ProtoEvent("site-b", 4, 2, v1::SITTING_DOWN, 2.0));
  for (const auto& [ns, dim, count] : {std::tuple<std::string, int, int>{"site-a", 8, 1}, {"site-b", 4, 2}}) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::QueryLtmResponse resp;
    ASSERT_TRUE(stub_->QueryLtm(&ctx, ProtoQuery(ns, dim, 0), &resp).ok());
    EXPECT_EQ(resp.hits_size(), count);
    for (const auto& h : resp.hits()) EXPECT_EQ(h.event().namespace_(), ns);
  }
  auto stats = Stats();
  ASSERT_EQ(stats.namespaces_size(), 2);
  EXPECT_EQ(stats.namespaces(0).dimension(), 8);
  EXPECT_EQ(stats.namespaces(1).dimension(), 4);
}

TEST_F(MemoryServiceTest, PersistsAcrossRestartWithEitherIndex) {
  for (int i = 0; i < 20; ++i)
    Add(ProtoEvent("site", 8, i % 6, v1::STAIR_DESCENSION, i, "e" + std::to_string(i)));
  Restart({"--index", "hnsw"});
  auto stats = Stats();
  EXPECT_EQ(stats.index_kind(), "hnsw");
  ASSERT_EQ(stats.namespaces_size(), 1);
  EXPECT_EQ(stats.namespaces(0).events(), 20);
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::QueryLtmRequest q = ProtoQuery("site", 8, 0);
  q.set_top_k(3);
  v1::QueryLtmResponse resp;
  ASSERT_TRUE(stub_->QueryLtm(&ctx, q, &resp).ok());
  ASSERT_EQ(resp.hits_size(), 3);
  EXPECT_NEAR(resp.hits(0).text_similarity(), 1.0, 1e-5);
  Restart();  // back to exact
  EXPECT_EQ(Stats().namespaces(0).events(), 20);
  // STM is in memory only: a restart starts with no sessions.
  grpc::ClientContext lctx;
  SetDeadline(&lctx);
  v1::ListSessionsResponse sessions;
  ASSERT_TRUE(stub_->ListSessions(&lctx, v1::ListSessionsRequest(), &sessions).ok());
  EXPECT_EQ(sessions.sessions_size(), 0);
}

TEST_F(MemoryServiceTest, HealthAndReflection) {
  auto health = grpc::health::v1::Health::NewStub(server_->channel());
  for (const char* service : {"", "locomem.v1.MemoryService"}) {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    ASSERT_TRUE(health->Check(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  }
  const std::string cmd = "/usr/bin/python3 " + std::string(LOCOMEM_SOURCE_DIR) +
                          "/tests/memory/reflection_probe.py " + server_->address() +
                          " locomem.v1.MemoryService 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) out += buf;
  const int rc = ::pclose(p);
  LOCOMEM_REQUIRE_INSTALLED(!(WIFEXITED(rc) && WEXITSTATUS(rc) == 3), "python3 grpc_tools not available");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("locomem.v1.MemoryService"), std::string::npos) << out;
  EXPECT_NE(out.find("grpc.health.v1.Health"), std::string::npos) << out;
  EXPECT_NE(out.find("DESCRIBED locomem/v1/memory.proto"), std::string::npos) << out;
}

TEST_F(MemoryServiceTest, ExpiredDeadlineIsReported) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() - std::chrono::seconds(1));
  v1::ListSessionsResponse resp;
  EXPECT_EQ(stub_->ListSessions(&ctx, v1::ListSessionsRequest(), &resp).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST(MemoryServiceConfigTest, MetricsOversizeAndConfigErrors) {
  TempDir dir;
  const int metrics_port = locomem::testing::PickFreePort();
  const std::string cfg = dir.File("memory.yaml");
  std::ofstream(cfg) << "max_message_bytes: 65536\n"
                        "maintenance_interval_seconds: 0.2\n"
                        "stm:\n  retention_seconds: 30\n"
                        "ltm:\n  index: hnsw\n  weights:\n    similarity: 0.65\n";
  MemoryServer::Options o;
  o.db = dir.File("m.db");
  o.extra_args = {"--config", cfg, "--metrics-listen", locomem::testing::LoopbackAddress(metrics_port)};
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;
  auto stub = server->Stub();
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::AddLtmEventRequest req;
    *req.mutable_event() = ProtoEvent("big", 40000, 0, v1::SITTING_DOWN, 1.0);  // ~320 KB > 64 KiB
    v1::AddLtmEventResponse resp;
    EXPECT_EQ(stub->AddLtmEvent(&ctx, req, &resp).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  {
    grpc::ClientContext ctx;
    SetDeadline(&ctx);
    v1::GetLtmStatsResponse resp;
    ASSERT_TRUE(stub->GetLtmStats(&ctx, v1::GetLtmStatsRequest(), &resp).ok());
    EXPECT_EQ(resp.index_kind(), "hnsw");
  }
  httplib::Client http("127.0.0.1", metrics_port);
  http.set_read_timeout(10, 0);
  std::string body;
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        auto res = http.Get("/metrics");
        if (!res || res->status != 200) return false;
        body = res->body;
        return body.find("locomem_memory_maintenance_runs_total") != std::string::npos &&
               body.find("rpc=\"GetLtmStats\"") != std::string::npos;
      },
      std::chrono::seconds(30)))
      << body;
  EXPECT_NE(body.find("locomem_memory_requests_total"), std::string::npos);
  EXPECT_NE(body.find("locomem_memory_request_duration_seconds_bucket"), std::string::npos);
  EXPECT_NE(body.find("locomem_memory_stm_sessions"), std::string::npos);
  EXPECT_EQ(server->process().Terminate(), 0);

  // Unknown key: exit code 2 and a message naming it.
  std::ofstream(cfg) << "ltm:\n  indx: hnsw\n";
  locomem::testing::ChildProcess::Options po;
  po.path = locomem::testing::BinaryPath("services/memory/locomem-memory");
  po.args = {"--config", cfg, "--db", dir.File("x.db"), "--listen", "127.0.0.1:0"};
  po.log_file = dir.File("bad.log");
  auto bad = locomem::testing::ChildProcess::Start(po);
  ASSERT_NE(bad, nullptr);
  EXPECT_EQ(bad->Wait(std::chrono::seconds(30)), 2);
  EXPECT_NE(bad->Log().find("config: unknown key 'ltm.indx' (known: index, sync,"), std::string::npos)
      << bad->Log();

  // --help documents the flags and exits 0.
  po.args = {"--help"};
  po.log_file = dir.File("help.log");
  auto help = locomem::testing::ChildProcess::Start(po);
  ASSERT_NE(help, nullptr);
  EXPECT_EQ(help->Wait(std::chrono::seconds(30)), 0);
  EXPECT_NE(help->Log().find("--db"), std::string::npos);
}

TEST(MemoryServiceConfigTest, EnvironmentOverridesTheDatabasePath) {
  TempDir dir;
  MemoryServer::Options o;
  o.db = dir.File("flag.db");
  const std::string env_db = dir.File("env.db");
  // The flag wins over the environment; without the flag the env var is used.
  o.env["LOCOMEM_MEMORY_DB"] = env_db;
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;
  EXPECT_EQ(server->process().Terminate(), 0);
  EXPECT_TRUE(std::ifstream(dir.File("flag.db")).good());
  EXPECT_FALSE(std::ifstream(env_db).good());

  locomem::testing::ChildProcess::Options po;
  po.path = locomem::testing::BinaryPath("services/memory/locomem-memory");
  const int port = locomem::testing::PickFreePort();
  po.args = {"--listen", locomem::testing::LoopbackAddress(port)};
  po.env["LOCOMEM_MEMORY_DB"] = env_db;
  po.log_file = dir.File("env.log");
  auto child = locomem::testing::ChildProcess::Start(po);
  ASSERT_NE(child, nullptr);
  ASSERT_TRUE(
      locomem::testing::WaitForGrpcServing(locomem::testing::LoopbackAddress(port), std::chrono::seconds(60)))
      << child->Log();
  EXPECT_EQ(child->Terminate(), 0);
  EXPECT_TRUE(std::ifstream(env_db).good());
}

}  // namespace
}  // namespace locomem::memory::testing
