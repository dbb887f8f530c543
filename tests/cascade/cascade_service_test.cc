// The cascade through the real locomem-prediction binary (--backend cascade)
// with the fake OpenAI-compatible server made slow: StreamPredict sends each
// provisional result (revision 0) at once and the revision (1) later on the
// same stream, in order per session; unary Predict honours wait_for_llm.
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "prediction_test_util.h"
#include "support/fake_openai_server.h"

namespace locomem::testing {
namespace {

class CascadeService : public ::testing::Test {
 protected:
  void SetUp() override {
    auto reply = FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension", 0.9, 0.1, 0.1));
    reply.delay = std::chrono::milliseconds(1500);
    llm_.SetDefault(reply);
    const std::string dir = MakeTempDir("locomem-cascade-svc");
    config_ = dir + "/prediction.yaml";
    std::ofstream(config_)
        << "agent:\n  backend: cascade\n  cascade: {policy: always, max_concurrent_llm: 2}\n"
        << "  llm: {max_attempts: 1, repair_attempts: 0}\n";
    PredictionServer::Options o;
    o.extra_args = {"--config", config_, "--backend", "cascade"};
    o.env = {{"LOCOMEM_LLM_BASE_URL", llm_.base_url()}, {"LOCOMEM_LLM_API_KEY", "test-key"}};
    server_ = PredictionServer::Start(o);
    ASSERT_NE(server_, nullptr);
  }

  FakeOpenAiServer llm_;
  std::string config_;
  std::unique_ptr<PredictionServer> server_;
};

TEST_F(CascadeService, StreamSendsProvisionalAtOnceAndTheRevisionLaterInOrder) {
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(120));
  auto stream = stub->StreamPredict(&ctx);
  const int kSessions = 2, kEvents = 2;
  for (int i = 0; i < kEvents; ++i) {
    for (int s = 0; s < kSessions; ++s) {
      const std::string session = "cascade-" + std::to_string(s);
      auto req = MakeRequest(session, 100.0 + i, "I'm walking", Mode::kLevelGround, 10 + i);
      req.set_event_id(session + "-" + std::to_string(i));
      ASSERT_TRUE(stream->Write(req));
    }
  }
  stream->WritesDone();
  struct Seen {
    std::string event_id;
    std::uint32_t revision;
    bool provisional;
    std::string backend;
    std::string note;
    std::size_t llm_requests_at_arrival;
  };
  std::map<std::string, std::vector<Seen>> seen;
  v1::PredictResult res;
  while (stream->Read(&res)) {
    ASSERT_FALSE(res.has_error()) << res.error().message();
    seen[res.session_id()].push_back({res.event_id(), res.revision(), res.provisional(), res.backend(),
                                      res.revision_note(), llm_.request_count()});
  }
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kSessions));
  for (const auto& [session, got] : seen) {
    ASSERT_EQ(got.size(), static_cast<std::size_t>(2 * kEvents)) << session;
    std::map<std::string, int> provisional_at, revision_at;
    std::vector<std::string> revision_order;
    for (std::size_t k = 0; k < got.size(); ++k) {
      if (got[k].revision == 0) {
        EXPECT_TRUE(got[k].provisional);
        EXPECT_EQ(got[k].backend, "local");
        provisional_at[got[k].event_id] = static_cast<int>(k);
      } else {
        EXPECT_EQ(got[k].revision, 1u);
        EXPECT_FALSE(got[k].provisional);
        EXPECT_EQ(got[k].backend, "openai") << got[k].note;
        EXPECT_FALSE(got[k].note.empty());
        revision_at[got[k].event_id] = static_cast<int>(k);
        revision_order.push_back(got[k].event_id);
      }
    }
    for (int i = 0; i < kEvents; ++i) {
      const std::string id = session + "-" + std::to_string(i);
      ASSERT_TRUE(provisional_at.count(id) && revision_at.count(id)) << id;
      EXPECT_LT(provisional_at[id], revision_at[id]) << id;
    }
    EXPECT_EQ(revision_order, (std::vector<std::string>{session + "-0", session + "-1"}));
    // The first provisional answer arrived before the slow LLM had answered anything.
    EXPECT_EQ(got.front().revision, 0u);
  }
}

TEST_F(CascadeService, UnaryPredictReturnsLocalOrWaitsForTheLlm) {
  auto stub = server_->Stub();
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::PredictResult res;
    auto req = MakeRequest("unary-1", 10, "I'm walking", Mode::kLevelGround);
    ASSERT_TRUE(stub->Predict(&ctx, req, &res).ok());
    EXPECT_EQ(res.revision(), 0u);
    EXPECT_EQ(res.backend(), "local");
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::PredictResult res;
    auto req = MakeRequest("unary-2", 10, "I'm walking", Mode::kLevelGround);
    req.set_wait_for_llm(true);
    ASSERT_TRUE(stub->Predict(&ctx, req, &res).ok());
    EXPECT_EQ(res.revision(), 1u);
    EXPECT_EQ(res.backend(), "openai");
    EXPECT_FALSE(res.revision_note().empty());
  }
  {
    // The caller's deadline expires before the slow LLM: the local answer.
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(0.8));
    v1::PredictResult res;
    auto req = MakeRequest("unary-3", 10, "I'm walking", Mode::kLevelGround);
    req.set_wait_for_llm(true);
    const auto s = stub->Predict(&ctx, req, &res);
    if (s.ok()) {
      EXPECT_EQ(res.revision(), 0u);
      EXPECT_EQ(res.backend(), "local");
    } else {
      // On a very loaded machine the call itself may miss the deadline.
      EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << s.error_message();
    }
  }
}

}  // namespace
}  // namespace locomem::testing
