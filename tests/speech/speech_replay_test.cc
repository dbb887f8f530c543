// Spoken decisions replayed from their kept audio: the real locomem-prediction
// keeps the WAV it heard, `locomem decisions replay` hears it again with
// PocketSphinx (the same words and confidence, so the same answer), and a
// what-if recogniser setting shows up as a difference in what was heard.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>

#include "locomem/synth/speech.h"
#include "prediction_test_util.h"
#include "support/installed.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

struct ToolRun {
  int code = -1;
  std::string out;
};

class SpeechReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                              "flite or sox is not installed: no speech to render");
    dir_ = MakeTempDir("locomem-speech-replay");
    const std::string config = dir_ + "/prediction.yaml";
    std::ofstream(config) << "decisions:\n  keep_inputs: all\n";
    PredictionServer::Options o;
    o.extra_args = {"--config", config};
    server_ = PredictionServer::Start(o);
    ASSERT_NE(server_, nullptr);
  }

  /// A spoken command (no text) over gRPC; returns the event id.
  std::string Speak(const std::string& session, double t, const std::string& words, Mode scene) {
    auto wav = synth::RenderSpeech(words, {});
    EXPECT_TRUE(wav.ok()) << wav.status().ToString();
    auto req = MakeRequest(session, t, "", scene);
    req.set_audio(wav.ok() ? *wav : std::string());
    auto stub = server_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::PredictResult res;
    const grpc::Status s = stub->Predict(&ctx, req, &res);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return res.event_id();
  }

  ToolRun Replay(const std::vector<std::string>& extra) {
    ChildProcess::Options o;
    o.path = BinaryPath("clients/cli/locomem");
    o.args = {"decisions", "--db", server_->dir() + "/prediction.db", "replay"};
    o.args.insert(o.args.end(), extra.begin(), extra.end());
    o.stdout_file = dir_ + "/replay" + std::to_string(runs_) + ".out";
    o.log_file = dir_ + "/replay" + std::to_string(runs_++) + ".err";
    std::string err;
    auto child = ChildProcess::Start(o, &err);
    ToolRun run;
    if (!child) {
      ADD_FAILURE() << err;
      return run;
    }
    run.code = child->Wait(std::chrono::seconds(120)).value_or(-1);
    std::ifstream in(o.stdout_file);
    std::stringstream ss;
    ss << in.rdbuf();
    run.out = ss.str() + child->Log();
    return run;
  }

  std::string dir_;
  std::unique_ptr<PredictionServer> server_;
  int runs_ = 0;
};

TEST_F(SpeechReplayTest, TheKeptAudioIsHeardAgainAndGivesTheSameAnswer) {
  const double t0 = 10.0;
  ASSERT_FALSE(Speak("worker-1", t0, "I'm climbing down the ladder.", Mode::kConstructionLadderDown).empty());
  ASSERT_FALSE(Speak("worker-1", t0 + 2, "Going up the stairs.", Mode::kStairAscension).empty());

  ToolRun same = Replay({});
  EXPECT_EQ(same.code, 0) << same.out;
  EXPECT_NE(same.out.find("2 replayed: 2 the same, 0 different"), std::string::npos) << same.out;

  // A what-if recogniser (the generic English model instead of the site's
  // domain model) hears the same audio otherwise: replay ran the recogniser.
  const std::string what_if = dir_ + "/generic.yaml";
  std::ofstream(what_if) << "agent:\n  speech:\n    pocketsphinx:\n      language_model: generic\n";
  ToolRun generic = Replay({"--config", what_if});
  EXPECT_NE(generic.code, 0) << generic.out;
  EXPECT_TRUE(generic.out.find("asr confidence: ") != std::string::npos ||
              generic.out.find("transcript: '") != std::string::npos)
      << generic.out;
}

}  // namespace
}  // namespace locomem::testing
