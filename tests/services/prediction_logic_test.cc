// PredictionLogic in-process (no network): the real local backend, the real
// embedded memory (SQLite in a temp dir) and the real pipeline.
#include "locomem/prediction/prediction_logic.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <future>
#include <map>
#include <mutex>

#include "locomem/agent/agent.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/prediction/memory_link.h"
#include "locomem/service/remote_memory.h"
#include "prediction_test_util.h"

namespace locomem::prediction {
namespace {

using testing::MakeRequest;

class PredictionLogicTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("locomem-logic");
    memory::EmbeddedMemoryConfig mc;
    mc.db_path = dir_ + "/ltm.db";
    auto mem = memory::EmbeddedMemory::Open(mc);
    ASSERT_TRUE(mem.ok()) << mem.status().ToString();
    link_ = std::make_unique<MemoryLink>(std::shared_ptr<memory::MemoryBackend>(std::move(mem).value()),
                                         MemoryLink::Options{});
    link_->Start();
    agent::AgentOptions ao;
    ao.memory = link_->memory();  // only the configured backend, local
    // Named defaults, not temporaries: GCC 12 at -O3 reports a false
    // maybe-uninitialized for a temporary config's strings (GCC bug 107138).
    const agent::AgentConfig defaults;
    auto agent = agent::Agent::Create(defaults, std::move(ao));
    ASSERT_TRUE(agent.ok()) << agent.status().ToString();
    LogicOptions lo;
    lo.executor.workers = 3;
    logic_ = std::make_unique<PredictionLogic>(lo, std::move(agent).value(), *link_, metrics_);
  }
  void TearDown() override {
    logic_.reset();
    link_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string dir_;
  PredictionMetrics metrics_;
  std::unique_ptr<MemoryLink> link_;
  std::unique_ptr<PredictionLogic> logic_;
};

TEST_F(PredictionLogicTest, PredictStoresInStmAndLtm) {
  auto req = MakeRequest("w1", 10, "I'm climbing down the ladder", Mode::kVerticalLadderDown);
  req.set_event_id("e1");
  auto r = logic_->Predict(req, {});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->event_id(), "e1");
  EXPECT_FALSE(r->degraded());
  v1::GetSessionRequest g;
  g.set_session_id("w1");
  auto s = logic_->GetSession(g, {});
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->entries_size(), 1);
  EXPECT_EQ(s->entries(0).event_id(), "e1");
  v1::FeedbackRequest fb;
  fb.set_event_id("e1");
  fb.set_confirmed_mode_name("Vertical Ladder Down Climbing");
  auto f = logic_->SubmitFeedback(fb, {});
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->confirmed_mode(), v1::VERTICAL_LADDER_DOWN_CLIMBING);
}

TEST_F(PredictionLogicTest, AsyncResultsArriveInOrderPerSession) {
  std::mutex mu;
  std::map<std::string, std::vector<std::string>> order;
  std::atomic<int> remaining{12};
  std::promise<void> all;
  for (int i = 0; i < 4; ++i) {
    for (const std::string session : {"a", "b", "c"}) {
      auto req = MakeRequest(session, 1.0 + i, "I'm walking", Mode::kLevelGround, 20 + i);
      req.set_event_id(session + std::to_string(i));
      ASSERT_TRUE(logic_
                      ->PredictAsync(req, {},
                                     [&](Result<v1::PredictResult> r) {
                                       ASSERT_TRUE(r.ok()) << r.status().ToString();
                                       {
                                         std::lock_guard lock(mu);
                                         order[r->session_id()].push_back(r->event_id());
                                       }
                                       if (--remaining == 0) all.set_value();
                                     })
                      .ok());
    }
  }
  all.get_future().wait();
  for (const std::string session : {"a", "b", "c"}) {
    ASSERT_EQ(order[session].size(), 4u);
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(order[session][static_cast<std::size_t>(i)], session + std::to_string(i));
  }
}

TEST_F(PredictionLogicTest, ValidationHappensBeforeQueueing) {
  auto req = MakeRequest("w", 1, "go", Mode::kLevelGround);
  req.set_condition(static_cast<v1::Condition>(42));
  EXPECT_EQ(logic_->PredictAsync(req, {}, [](Result<v1::PredictResult>) { FAIL(); }).code(),
            StatusCode::kInvalidArgument);
  req = MakeRequest("w", 1, "go", Mode::kLevelGround);
  req.set_backend("openai");  // not configured in this test
  EXPECT_EQ(logic_->Predict(req, {}).status().code(), StatusCode::kInvalidArgument);
  req = MakeRequest("w", 1, "go", Mode::kLevelGround);
  for (int i = 0; i < 3; ++i) req.add_frames("x");
  req.clear_grid();
  EXPECT_EQ(logic_->Predict(req, {}).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(PredictionLogicTest, ConditionPerRequestAndDeadline) {
  auto req = MakeRequest("cond", 1, "I'm walking", Mode::kLevelGround);
  req.set_condition(v1::NO_MEM);
  auto r = logic_->Predict(req, {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->condition(), v1::NO_MEM);
  v1::GetSessionRequest g;
  g.set_session_id("cond");
  EXPECT_EQ(logic_->GetSession(g, {}).status().code(), StatusCode::kNotFound);  // NoMem stores nothing
  CallContext late;
  late.deadline = Clock::now() - std::chrono::milliseconds(1);
  EXPECT_EQ(logic_->Predict(MakeRequest("cond", 2, "go", Mode::kLevelGround), late).status().code(),
            StatusCode::kDeadlineExceeded);
  CallContext gone;
  gone.cancelled = [] { return true; };
  EXPECT_EQ(logic_->Predict(MakeRequest("cond", 3, "go", Mode::kLevelGround), gone).status().code(),
            StatusCode::kCancelled);
}

TEST_F(PredictionLogicTest, EndSessionForgetsTheSession) {
  ASSERT_TRUE(logic_->Predict(MakeRequest("end", 1, "I'm walking", Mode::kLevelGround), {}).ok());
  v1::EndSessionRequest e;
  e.set_session_id("end");
  auto r = logic_->EndSession(e, {});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->existed());
  auto again = logic_->EndSession(e, {});
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->existed());
}

// The service's monitored memory passes fitted-model calls on: "no model
// yet" is an answer, not a memory failure; an unreachable remote store is.
TEST(MemoryLinkModels, ModelCallsPassThroughAndOnlyTransportFailuresMarkTheLinkDown) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("locomem-link-models-" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  {
    memory::EmbeddedMemoryConfig mc;
    mc.db_path = dir + "/ltm.db";
    auto mem = memory::EmbeddedMemory::Open(mc);
    ASSERT_TRUE(mem.ok()) << mem.status().ToString();
    MemoryLink link(std::shared_ptr<memory::MemoryBackend>(std::move(mem).value()), MemoryLink::Options{});
    link.Start();
    EXPECT_EQ(link.memory()->GetModel("site-a", ModelKind::kFusion).status().code(), StatusCode::kNotFound);
    EXPECT_TRUE(link.reachable());
    StoredModel m;
    m.ns = "site-a";
    m.body = R"({"w":1})";
    auto put = link.memory()->PutModel(m);
    ASSERT_TRUE(put.ok()) << put.status().ToString();
    EXPECT_EQ(put->version, 1);
    EXPECT_EQ(link.memory()->GetModel("site-a", ModelKind::kFusion).value().id, put->id);
  }
  {
    service::RemoteMemoryOptions ro;
    ro.target = "127.0.0.1:1";  // nothing listens there
    MemoryLink::Options lo;
    lo.remote = true;
    lo.call_timeout = std::chrono::milliseconds(500);
    lo.probe_interval = std::chrono::seconds(60);
    MemoryLink link(std::make_shared<service::RemoteMemory>(ro), lo);
    link.Start();
    const auto got = link.memory()->GetModel("site-a", ModelKind::kFusion);
    EXPECT_TRUE(MemoryLink::IsTransportFailure(got.status())) << got.status().ToString();
    EXPECT_FALSE(link.reachable());
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace
}  // namespace locomem::prediction
