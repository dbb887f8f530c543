// agent::Agent with real parts: the local backend, the real embedded memory
// (SQLite in a temp dir), and for the cascade the fake LLM server.
#include "locomem/agent/agent.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>

#include "pipeline_support.h"
#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;
using testing::OpenMemory;
using testing::TempDir;

Event Ev(const std::string& session, double t, const std::string& command, const std::string& id = "") {
  Event e;
  e.session_id = session;
  e.event_id = id;
  e.timestamp = t;
  e.command = command;
  e.frames = testing::SyntheticFrames();
  return e;
}

class AgentTest : public ::testing::Test {
 protected:
  // Named defaults, not temporaries: GCC 12 at -O3 reports a false
  // maybe-uninitialized for a temporary config's strings (GCC bug 107138).
  const AgentConfig defaults_;
  std::unique_ptr<Agent> Make(const AgentConfig& cfg) {
    memory_ = OpenMemory(dir_.file("memory.sqlite"));
    EXPECT_NE(memory_, nullptr);
    AgentOptions o;
    o.memory = memory_;
    auto a = Agent::Create(cfg, std::move(o));
    EXPECT_TRUE(a.ok()) << a.status().ToString();
    return a.ok() ? std::move(a).value() : nullptr;
  }

  /// A cascade whose LLM (the fake `server`) always answers Stair Ascension and is always asked.
  static AgentConfig CascadeAskingAlways(FakeOpenAiServer& server) {
    server.SetDefault(
        FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception("Stair Ascension", 0.9, 0.1, 0.1, 0.6)));
    AgentConfig cfg;
    cfg.backend = BackendKind::kCascade;
    cfg.llm.base_url = server.base_url();
    cfg.cascade.policy = cascade::LlmPolicy::kAlways;
    return cfg;
  }

  TempDir dir_;
  std::shared_ptr<memory::EmbeddedMemory> memory_;
};

TEST_F(AgentTest, PipelineConfigPredictsAndStoresInStmAndLtm) {
  auto agent = Make(defaults_);
  ASSERT_NE(agent, nullptr);
  auto a = agent->Predict(Ev("w1", 10, "I'm climbing down the ladder", "e1"), {});
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_FALSE(a->from_cascade);
  EXPECT_EQ(a->result.backend, "local");
  EXPECT_EQ(a->result.event_id, "e1");
  EXPECT_EQ(a->result.condition, Condition::kStmLtm);
  EXPECT_FALSE(a->result.degraded);
  EXPECT_TRUE(memory_->GetLtmEvent("e1").ok());
  auto stm = agent->Session("w1");
  ASSERT_TRUE(stm.ok()) << stm.status().ToString();
  ASSERT_EQ(stm->entries.size(), 1u);
  EXPECT_EQ(stm->entries[0].event_id, "e1");
  EXPECT_EQ(stm->entries[0].mode, a->result.final.mode);
}

TEST_F(AgentTest, GeneratesAnEventIdWhenNoneIsGiven) {
  auto agent = Make(defaults_);
  ASSERT_NE(agent, nullptr);
  auto a = agent->Predict(Ev("w1", 10, "I'm walking"), {});
  auto b = agent->Predict(Ev("w1", 11, "I'm walking"), {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->result.event_id.rfind("evt-", 0), 0u) << a->result.event_id;
  EXPECT_NE(a->result.event_id, b->result.event_id);
  EXPECT_TRUE(memory_->GetLtmEvent(b->result.event_id).ok());
}

TEST_F(AgentTest, CascadeConfigAnswersLocallyAndTheLlmRevises) {
  FakeOpenAiServer server;
  AgentConfig cfg = CascadeAskingAlways(server);
  cfg.llm.max_attempts = 1;
  auto agent = Make(cfg);
  ASSERT_NE(agent, nullptr);
  ASSERT_NE(agent->cascade(), nullptr);
  PredictOptions call;
  call.wait_for_llm = true;
  call.request.deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  auto a = agent->Predict(Ev("w1", 10, "I'm walking", "c1"), call);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_TRUE(a->from_cascade);
  EXPECT_EQ(a->revision, 1u) << a->revision_note;
  EXPECT_EQ(a->result.backend, "openai");
  EXPECT_EQ(a->result.final.mode, Mode::kStairAscension);
  ASSERT_TRUE(a->delivered.has_value());
  EXPECT_TRUE(a->delivered->from_llm);
  // Memory keeps the revision once the session's next event committed it (or the session ended).
  ASSERT_TRUE(agent->EndSession("w1").ok());
  auto stored = memory_->GetLtmEvent("c1");
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(stored->mode, Mode::kStairAscension);
}

TEST_F(AgentTest, CascadeStreamsItsRevisionToTheListener) {
  FakeOpenAiServer server;
  const AgentConfig cfg = CascadeAskingAlways(server);
  auto agent = Make(cfg);
  ASSERT_NE(agent, nullptr);
  std::promise<cascade::Revision> revised;
  cascade::CascadeListener l;
  l.on_revision = [&](const cascade::Revision& r) { revised.set_value(r); };
  auto a = agent->Predict(Ev("w1", 10, "I'm walking", "s1"), {}, l);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_TRUE(a->provisional);
  EXPECT_EQ(a->result.backend, "local");
  auto f = revised.get_future();
  ASSERT_EQ(f.wait_for(std::chrono::seconds(30)), std::future_status::ready);
  const cascade::Revision r = f.get();
  EXPECT_TRUE(r.from_llm) << r.error;
  EXPECT_EQ(r.result.final.mode, Mode::kStairAscension);
}

TEST_F(AgentTest, FeedbackLabelsTheEventWithinItsScopeOnly) {
  auto agent = Make(defaults_);
  ASSERT_NE(agent, nullptr);
  ASSERT_TRUE(agent->Predict(Ev("w1", 10, "I'm walking", "f1"), {}).ok());
  Agent::FeedbackScope other;
  other.session_id = "w2";
  auto hidden = agent->Feedback("f1", Mode::kSittingDown, other);
  EXPECT_EQ(hidden.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(hidden.status().message(), "no LTM event with id 'f1'");
  EXPECT_FALSE(memory_->GetLtmEvent("f1")->confirmed_mode.has_value());
  auto missing = agent->Feedback("nope", Mode::kSittingDown);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  auto labelled = agent->Feedback("f1", Mode::kSittingDown);
  ASSERT_TRUE(labelled.ok()) << labelled.status().ToString();
  EXPECT_EQ(labelled->confirmed_mode, Mode::kSittingDown);
  EXPECT_EQ(memory_->GetLtmEvent("f1")->confirmed_mode, Mode::kSittingDown);
}

TEST_F(AgentTest, EndSessionClearsStmAndTheThresholdCycles) {
  AgentConfig cfg;
  cfg.pipeline.threshold_step = 0.05;
  auto agent = Make(cfg);
  ASSERT_NE(agent, nullptr);
  ASSERT_TRUE(agent->Predict(Ev("w1", 10, "I'm walking", "a1"), {}).ok());
  auto second = agent->Predict(Ev("w1", 11, "I'm walking", "a2"), {});
  ASSERT_TRUE(second.ok());
  EXPECT_DOUBLE_EQ(second->result.threshold, ClarityThreshold(1, cfg.pipeline));
  EXPECT_EQ(agent->SessionStateCount(), 1u);
  auto ended = agent->EndSession("w1");
  ASSERT_TRUE(ended.ok()) << ended.status().ToString();
  EXPECT_TRUE(*ended);
  EXPECT_EQ(agent->Session("w1").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(agent->SessionStateCount(), 0u);
  auto again = agent->EndSession("w1");
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(*again);
  auto fresh = agent->Predict(Ev("w1", 12, "I'm walking", "a3"), {});
  ASSERT_TRUE(fresh.ok());
  EXPECT_DOUBLE_EQ(fresh->result.threshold, ClarityThreshold(0, cfg.pipeline));
}

TEST_F(AgentTest, InvalidEventIsRefusedNamingTheFieldAndChangesNothing) {
  auto agent = Make(defaults_);
  ASSERT_NE(agent, nullptr);
  struct Case {
    Event event;
    std::string field;
  };
  std::vector<Case> cases = {{Ev("", 10, "I'm walking", "b1"), "session_id"},
                             {Ev("bad session", 10, "I'm walking", "b2"), "session_id"},
                             {Ev("w1", -1, "I'm walking", "b3"), "timestamp"},
                             {Ev("w1", 10, "   ", "b4"), "command"},
                             {Ev("w1", 10, "I'm walking", std::string(200, 'x')), "event_id"}};
  for (Case& c : cases) {
    const std::string id = c.event.event_id;
    auto r = agent->Predict(std::move(c.event), {});
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(r.status().message().find(c.field), std::string::npos) << r.status().ToString();
    EXPECT_EQ(memory_->GetLtmEvent(id).status().code(), StatusCode::kNotFound) << c.field;
  }
  EXPECT_EQ(agent->Session("w1").status().code(), StatusCode::kNotFound);
  PredictOptions unknown;
  unknown.backend = "nope";
  auto r = agent->Predict(Ev("w1", 10, "I'm walking"), unknown);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("backend: 'nope'"), std::string::npos) << r.status().ToString();
}

TEST_F(AgentTest, KnownUnreachableMemoryAnswersNoMemDegraded) {
  auto agent = Make(defaults_);
  ASSERT_NE(agent, nullptr);
  PredictOptions call;
  call.request.memory_unreachable = true;
  auto a = agent->Predict(Ev("w1", 10, "I'm walking", "d1"), call);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->result.condition, Condition::kNoMem);
  EXPECT_TRUE(a->result.degraded);
  EXPECT_EQ(a->result.fallback_reason, "memory store unreachable: answered without memory (NoMem)");
  EXPECT_EQ(memory_->GetLtmEvent("d1").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(agent->Session("w1").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace locomem::agent
