// How well a command was heard flows on: vagueness, clarity, the chain of
// thought, the summary (which STM and LTM keep) and the result.
#include "locomem/agent/speech/hearing.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/pipeline.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/synth/synth.h"

namespace locomem::agent::speech {
namespace {

Frames GridOf(Mode mode) {
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", synth::TileGrid(synth::RenderFrames(mode, 3)), jpeg);
  auto frames = DecodeGrid(std::string(jpeg.begin(), jpeg.end()));
  EXPECT_TRUE(frames.ok()) << frames.status().ToString();
  return frames.ok() ? *frames : Frames{};
}

HeardCommand Heard(const std::string& text, double confidence, bool is_command = true) {
  HeardCommand h;
  h.transcript = text;
  h.confidence = confidence;
  h.recognizer = "pocketsphinx";
  h.is_command = is_command;
  return h;
}

PredictionResult Predict(Pipeline& p, const std::string& session, std::optional<HeardCommand> heard) {
  Event ev;
  ev.session_id = session;
  ev.timestamp = 100;
  ev.command = "i'm climbing down the vertical ladder";
  ev.frames = GridOf(Mode::kVerticalLadderDown);
  ev.heard = std::move(heard);
  auto r = p.Predict(std::move(ev));
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : PredictionResult{};
}

TEST(Hearing, APoorlyHeardCommandIsVaguerAndLessClearAndSaysSo) {
  PipelineConfig cfg;
  cfg.condition = Condition::kNoMem;
  Pipeline p(cfg, local::MakeLocalBackend(), nullptr, nullptr, nullptr);
  const auto text = Predict(p, "text", std::nullopt);
  const auto sure = Predict(p, "sure", Heard("i'm climbing down the vertical ladder", 0.97));
  const auto unsure = Predict(p, "unsure", Heard("i'm climbing down the vertical ladder", 0.3));
  EXPECT_FALSE(text.heard.has_value());
  ASSERT_TRUE(unsure.heard.has_value());
  EXPECT_DOUBLE_EQ(unsure.heard->confidence, 0.3);
  // Vagueness is at least 1 - confidence, so clarity falls.
  EXPECT_GE(unsure.initial.scores.vagueness, 0.7);
  EXPECT_LT(unsure.clarity, sure.clarity);
  EXPECT_LE(sure.clarity, text.clarity + 1e-12);
  // The command is weighed by the fusion model's vague term, not its clear
  // ones (how much each counts is fitted: docs/LOCAL_BACKEND.md).
  EXPECT_NE(unsure.initial.chain_of_thought.find("vagueness 0.7"), std::string::npos)
      << unsure.initial.chain_of_thought;
  // What was heard and how sure: chain of thought and summary (stored in STM/LTM).
  EXPECT_NE(unsure.final.chain_of_thought.find("heard 'i'm climbing down the vertical ladder' (0.30"),
            std::string::npos)
      << unsure.final.chain_of_thought;
  EXPECT_NE(unsure.final.short_summary.find("(0.30, pocketsphinx)"), std::string::npos);
  EXPECT_EQ(text.final.chain_of_thought.find("heard '"), std::string::npos);
}

TEST(Hearing, StmKeepsTheTranscript) {
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = ":memory:";
  auto mem = memory::EmbeddedMemory::Open(mc);
  ASSERT_TRUE(mem.ok()) << mem.status().ToString();
  std::shared_ptr<memory::MemoryBackend> memory(std::move(mem).value());
  PipelineConfig cfg;
  cfg.condition = Condition::kStmOnly;
  Pipeline p(cfg, local::MakeLocalBackend(), nullptr, nullptr, memory);
  Predict(p, "stm-heard", Heard("i'm climbing down the vertical ladder", 0.62));
  auto stm = memory->GetStmContext("stm-heard", std::nullopt, {});
  ASSERT_TRUE(stm.ok()) << stm.status().ToString();
  ASSERT_EQ(stm->entries.size(), 1u);
  EXPECT_EQ(stm->entries[0].command, "i'm climbing down the vertical ladder");
  EXPECT_NE(stm->entries[0].short_summary.find("heard 'i'm climbing down the vertical ladder' (0.62"),
            std::string::npos)
      << stm->entries[0].short_summary;
}

TEST(Hearing, TextWinsOverAudioAndVaguenessStays) {
  Perception p;
  p.scores.vagueness = 0.2;
  p.chain_of_thought = "Frames show a ladder.";
  ApplyHearing(p, Heard("i'm walking", 0.4, /*is_command=*/false));
  EXPECT_DOUBLE_EQ(p.scores.vagueness, 0.2);
  EXPECT_NE(p.chain_of_thought.find("the command sent as text was used"), std::string::npos);
  // Idempotent: applying twice changes nothing more.
  const Perception once = p;
  ApplyHearing(p, Heard("i'm walking", 0.4, false));
  EXPECT_EQ(p.chain_of_thought, once.chain_of_thought);
  EXPECT_EQ(p.short_summary, once.short_summary);
  EXPECT_DOUBLE_EQ(HeardVagueness(0.1, Heard("x", 0.25)), 0.75);
  EXPECT_DOUBLE_EQ(HeardVagueness(0.9, Heard("x", 0.25)), 0.9);
}

}  // namespace
}  // namespace locomem::agent::speech
