// End to end: the pipeline with the openai backend against the fake server
// and the real EmbeddedMemory; the perception prompt carries the remembered
// places and the refinement prompt the LTM context.
#include <gtest/gtest.h>

#include "locomem/agent/embedders.h"
#include "locomem/agent/openai_backend.h"
#include "locomem/agent/pipeline.h"
#include "pipeline_support.h"
#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;

TEST(PipelineOpenAiTest, RefinementPromptContainsRetrievedEventsAndStm) {
  FakeOpenAiServer server;
  auto clear = FakeOpenAiServer::Perception("Construction Ladder Up Climbing", 0.95, 0.05, 0.05, 0.8);
  clear["short_summary"] = "Worker climbs the orange construction ladder";
  clear["primary_object"] = "construction ladder";
  auto vague = FakeOpenAiServer::Perception("Level-Ground Navigation", 0.3, 0.9, 0.9, 0.9);
  auto refined = FakeOpenAiServer::Perception("Construction Ladder Down Climbing", 0.8, 0.9, 0.9, 0.9);
  server.Enqueue(FakeOpenAiServer::ChatJson(clear));
  server.Enqueue(FakeOpenAiServer::ChatJson(vague));
  server.Enqueue(FakeOpenAiServer::ChatJson(refined));

  OpenAiConfig oc;
  oc.base_url = server.base_url();
  oc.model = "gpt-4o";
  auto backend = MakeOpenAiBackend(oc);
  ASSERT_TRUE(backend.ok());
  testing::TempDir dir;
  auto memory = testing::OpenMemory(dir.file("ltm.db"));
  ASSERT_NE(memory, nullptr);
  Pipeline p(PipelineConfig{}, *backend, std::make_shared<HashedTextEmbedder>(),
             std::make_shared<ImageDescriptorEmbedder>(), memory);

  Event e1;
  e1.session_id = "w1";
  e1.timestamp = 125.3;
  e1.command = "I'm climbing this construction ladder.";
  e1.frames = testing::SyntheticFrames(4);
  auto r1 = p.Predict(e1);
  ASSERT_TRUE(r1.ok()) << r1.status().ToString();
  EXPECT_FALSE(r1->refined);

  Event e2 = e1;
  e2.timestamp = 141.7;
  e2.command = "I'm walking forward.";
  auto r2 = p.Predict(e2);
  ASSERT_TRUE(r2.ok()) << r2.status().ToString();
  EXPECT_TRUE(r2->refined);
  EXPECT_EQ(r2->backend, "openai");
  EXPECT_EQ(r2->final.mode, Mode::kConstructionLadderDown);
  EXPECT_FALSE(r2->guard.overridden);  // CUp -> CDwn is allowed
  EXPECT_EQ(r2->llm_tokens, 2 * 200);

  const auto reqs = server.requests();
  ASSERT_EQ(reqs.size(), 3u);
  const std::string perceive2 = reqs[1].json()["messages"][1]["content"][0]["text"];
  EXPECT_NE(
      perceive2.find("Construction Ladder Up Climbing in a construction environment, interacting with a "
                     "construction ladder"),
      std::string::npos)
      << perceive2;
  // Place memory: the first event's frames are the same, so the perception
  // request recalls it (clear and consistent: self-labelled); the first
  // request had nothing to recall.
  EXPECT_NE(perceive2.find("1. Construction Ladder Up Climbing (self-labelled; frames similarity "),
            std::string::npos)
      << perceive2;
  EXPECT_NE(perceive2.find("): Worker climbs the orange construction ladder"), std::string::npos)
      << perceive2;
  const std::string perceive1 = reqs[0].json()["messages"][1]["content"][0]["text"];
  EXPECT_NE(perceive1.find("(none: no remembered scene looks like this one)"), std::string::npos)
      << perceive1;
  const auto refine = reqs[2].json();
  EXPECT_DOUBLE_EQ(refine["temperature"].get<double>(), 0.5);
  const std::string text = refine["messages"][1]["content"][0]["text"];
  EXPECT_NE(text.find("1. Construction Ladder Up Climbing: Worker climbs the orange construction ladder"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("Command was: \"I'm climbing this construction ladder.\""), std::string::npos);
  EXPECT_NE(text.find("- mode: Level-Ground Navigation"), std::string::npos);
  EXPECT_NE(text.find("At "), std::string::npos);
}

TEST(PipelineOpenAiTest, AnLlmOutageFailsThePerceptionWithUnavailable) {
  OpenAiConfig oc;
  oc.base_url = "http://127.0.0.1:" + std::to_string(locomem::testing::ClosedLoopbackPort()) + "/v1";
  oc.max_attempts = 1;
  auto backend = MakeOpenAiBackend(oc);
  ASSERT_TRUE(backend.ok());
  Pipeline p(PipelineConfig{}, *backend, nullptr, nullptr, nullptr);
  Event e;
  e.session_id = "w1";
  e.timestamp = 1;
  e.command = "walking";
  e.frames = testing::SyntheticFrames(0);
  RequestOptions o;
  o.condition = Condition::kNoMem;
  auto r = p.Predict(e, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("perception (openai)"), std::string::npos);
}

}  // namespace
}  // namespace locomem::agent
