// locomem-prediction over gRPC with the real binary on loopback: unary and
// streaming predictions for concurrent sessions, session calls, feedback,
// request limits, deadlines and health.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <map>
#include <set>
#include <thread>

#include "prediction_test_util.h"

namespace locomem::testing {
namespace {

class PredictionGrpcTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = PredictionServer::Start({}).release(); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(server_, nullptr); }

  static PredictionServer* server_;
};
PredictionServer* PredictionGrpcTest::server_ = nullptr;

TEST_F(PredictionGrpcTest, UnaryPredictReturnsTheFullResult) {
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::PredictResult res;
  const auto req = MakeRequest("unary-1", 10.0, "I'm climbing up the ladder", Mode::kVerticalLadderUp);
  const grpc::Status s = stub->Predict(&ctx, req, &res);
  ASSERT_TRUE(s.ok()) << s.error_message() << "\n" << server_->process().Log();
  EXPECT_EQ(res.session_id(), "unary-1");
  EXPECT_FALSE(res.event_id().empty());
  EXPECT_FALSE(res.request_id().empty());
  EXPECT_NE(res.perception().mode(), v1::LOCOMOTION_MODE_UNSPECIFIED);
  EXPECT_FALSE(res.perception().mode_name().empty());
  EXPECT_FALSE(res.perception().chain_of_thought().empty());
  EXPECT_GE(res.perception().scores().confidence(), 0.0);
  EXPECT_LE(res.perception().scores().confidence(), 1.0);
  EXPECT_EQ(res.backend(), "local");
  EXPECT_FALSE(res.degraded());
  EXPECT_EQ(res.condition(), v1::STM_LTM);
  EXPECT_DOUBLE_EQ(res.timestamp(), 10.0);
  std::set<std::string> stages;
  for (const auto& t : res.timings()) stages.insert(t.stage());
  EXPECT_TRUE(stages.contains("perceive"));
  EXPECT_TRUE(stages.contains("total"));
  EXPECT_TRUE(stages.contains("decode"));
}

TEST_F(PredictionGrpcTest, NineFramesAreAcceptedLikeAGrid) {
  auto stub = server_->Stub();
  v1::PredictRequest req;
  req.set_session_id("frames-1");
  req.set_timestamp(5);
  req.set_command("I'm walking forward");
  for (auto& f : SyntheticFramesPng(Mode::kLevelGround)) req.add_frames(f);
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::PredictResult res;
  const grpc::Status s = stub->Predict(&ctx, req, &res);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(res.session_id(), "frames-1");
}

TEST_F(PredictionGrpcTest, SessionsKeepTheirOwnShortTermMemory) {
  auto stub = server_->Stub();
  const std::vector<std::pair<std::string, Mode>> sessions = {
      {"iso-a", Mode::kStairAscension}, {"iso-b", Mode::kLevelGround}, {"iso-c", Mode::kSittingDown}};
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (const auto& [session, mode] : sessions) {
    threads.emplace_back([&, session = session, mode = mode] {
      auto s2 = server_->Stub();
      for (int i = 0; i < 3; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(DeadlineIn(60));
        v1::PredictResult res;
        auto req = MakeRequest(session, 100.0 + i, "event " + std::to_string(i), mode, 10 + i);
        req.set_event_id(session + "-e" + std::to_string(i));
        if (!s2->Predict(&ctx, req, &res).ok() || res.session_id() != session) ++failures;
      }
    });
  }
  for (auto& t : threads) t.join();
  ASSERT_EQ(failures.load(), 0);
  for (const auto& [session, mode] : sessions) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::GetSessionRequest req;
    req.set_session_id(session);
    v1::GetSessionResponse res;
    ASSERT_TRUE(stub->GetSession(&ctx, req, &res).ok());
    ASSERT_EQ(res.entries_size(), 3) << session;
    for (const auto& e : res.entries()) EXPECT_EQ(e.event_id().rfind(session + "-e", 0), 0u) << e.event_id();
    // Newest first.
    EXPECT_EQ(res.entries(0).event_id(), session + "-e2");
    EXPECT_EQ(res.lines_size(), 3);
  }
}

TEST_F(PredictionGrpcTest, StreamCarriesSeveralSessionsInOrder) {
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(120));
  auto stream = stub->StreamPredict(&ctx);
  const int kSessions = 3, kEvents = 4;
  for (int i = 0; i < kEvents; ++i) {
    for (int s = 0; s < kSessions; ++s) {
      const std::string session = "stream-" + std::to_string(s);
      auto req = MakeRequest(session, 200.0 + i, "I'm walking", Mode::kLevelGround, 100 + i);
      req.set_event_id(session + "-" + std::to_string(i));
      ASSERT_TRUE(stream->Write(req));
    }
  }
  stream->WritesDone();
  std::map<std::string, std::vector<std::string>> seen;
  v1::PredictResult res;
  while (stream->Read(&res)) {
    ASSERT_FALSE(res.has_error()) << res.error().message();
    seen[res.session_id()].push_back(res.event_id());
  }
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kSessions));
  for (const auto& [session, ids] : seen) {
    ASSERT_EQ(ids.size(), static_cast<std::size_t>(kEvents)) << session;
    for (int i = 0; i < kEvents; ++i)
      EXPECT_EQ(ids[static_cast<std::size_t>(i)], session + "-" + std::to_string(i));
  }
}

TEST_F(PredictionGrpcTest, ManyStreamsAtOnce) {
  const int kStreams = 4;
  std::vector<std::thread> threads;
  std::atomic<int> results{0}, errors{0};
  for (int k = 0; k < kStreams; ++k) {
    threads.emplace_back([&, k] {
      auto stub = server_->Stub();
      grpc::ClientContext ctx;
      ctx.set_deadline(DeadlineIn(120));
      auto stream = stub->StreamPredict(&ctx);
      for (int i = 0; i < 3; ++i) {
        auto req = MakeRequest("many-" + std::to_string(k), 10.0 + i, "I'm going up the stairs",
                               Mode::kStairAscension);
        if (!stream->Write(req)) break;
      }
      stream->WritesDone();
      v1::PredictResult res;
      while (stream->Read(&res)) {
        if (res.has_error()) {
          ++errors;
          ADD_FAILURE() << res.error().status() << ": " << res.error().message();
        } else {
          ++results;
        }
      }
      if (const grpc::Status s = stream->Finish(); !s.ok()) {
        ++errors;
        ADD_FAILURE() << "stream ended with " << s.error_code() << ": " << s.error_message();
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(results.load(), kStreams * 3);
}

// Streams `bad` then a valid event of the same session; returns the results
// (the refusal first: it is answered without running the pipeline).
std::vector<v1::PredictResult> StreamBadThenGood(PredictionServer& server, v1::PredictRequest bad,
                                                 const std::string& good_id) {
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  auto stream = stub->StreamPredict(&ctx);
  auto good = MakeRequest(bad.session_id(), bad.timestamp() + 1, "I'm walking", Mode::kLevelGround);
  good.set_event_id(good_id);
  EXPECT_TRUE(stream->Write(bad));
  EXPECT_TRUE(stream->Write(good));
  stream->WritesDone();
  std::vector<v1::PredictResult> out;
  v1::PredictResult res;
  while (stream->Read(&res)) out.push_back(res);
  EXPECT_TRUE(stream->Finish().ok());
  return out;
}

TEST_F(PredictionGrpcTest, ABadEventInAStreamDoesNotEndIt) {
  auto bad = MakeRequest("stream-bad", 1, "I'm walking", Mode::kLevelGround);
  bad.set_grid("not an image");
  bad.set_event_id("bad-1");
  const auto out = StreamBadThenGood(*server_, bad, "good-2");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].event_id(), "bad-1");
  EXPECT_TRUE(out[0].has_error());
  EXPECT_EQ(out[0].error().status(), "INVALID_ARGUMENT");
  EXPECT_EQ(out[1].event_id(), "good-2");
  EXPECT_FALSE(out[1].has_error());
}

TEST_F(PredictionGrpcTest, AnEventThatDoesNotDecodeIsAnsweredInTheStreamWhichGoesOn) {
  // Protobuf's parser refuses invalid UTF-8 in a string field; the service
  // decodes requests itself and says which field.
  auto bad = MakeRequest("stream-utf8", 1, "I'm walking \xC3\x28 on", Mode::kLevelGround);
  bad.set_event_id("bad-utf8-1");
  const auto out = StreamBadThenGood(*server_, bad, "good-utf8-2");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].event_id(), "bad-utf8-1") << "the refusal echoes the event's readable fields";
  EXPECT_EQ(out[0].session_id(), "stream-utf8");
  EXPECT_EQ(out[0].error().status(), "INVALID_ARGUMENT");
  EXPECT_EQ(out[0].error().message(), "command is not valid UTF-8 (at byte 12)");
  EXPECT_EQ(out[1].event_id(), "good-utf8-2");
  EXPECT_FALSE(out[1].has_error()) << out[1].error().message();
}

TEST_F(PredictionGrpcTest, UnaryCallsDecodeTheirRequestsAndSayWhatIsWrong) {
  auto stub = server_->Stub();
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::PredictResult out;
    const auto status =
        stub->Predict(&ctx, MakeRequest("unary-utf8", 1, "up \xFF", Mode::kLevelGround), &out);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(), "command is not valid UTF-8 (at byte 3)");
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::FeedbackRequest feedback;
    feedback.set_event_id("evt-\xFF");
    feedback.set_confirmed_mode(v1::LEVEL_GROUND_NAVIGATION);
    v1::FeedbackResponse out;
    const auto status = stub->SubmitFeedback(&ctx, feedback, &out);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(), "event_id is not valid UTF-8 (at byte 4)");
  }
  {
    // A valid call through the same path still works, including the reply.
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    v1::PredictResult out;
    ASSERT_TRUE(
        stub->Predict(&ctx, MakeRequest("unary-utf8", 2, "I'm walking", Mode::kLevelGround), &out).ok());
    EXPECT_EQ(out.session_id(), "unary-utf8");
    EXPECT_TRUE(out.has_perception());
  }
}

TEST_F(PredictionGrpcTest, BrokenStreamKeepsAcknowledgedEvents) {
  {
    auto stub = server_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    auto stream = stub->StreamPredict(&ctx);
    auto req = MakeRequest("broken-1", 50, "I'm walking", Mode::kLevelGround);
    req.set_event_id("ack-1");
    ASSERT_TRUE(stream->Write(req));
    v1::PredictResult res;
    ASSERT_TRUE(stream->Read(&res));  // acknowledged
    EXPECT_EQ(res.event_id(), "ack-1");
    ctx.TryCancel();  // the gateway goes away without closing the stream
  }
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(10));
  v1::GetSessionRequest req;
  req.set_session_id("broken-1");
  v1::GetSessionResponse res;
  ASSERT_TRUE(stub->GetSession(&ctx, req, &res).ok());
  ASSERT_EQ(res.entries_size(), 1);
  EXPECT_EQ(res.entries(0).event_id(), "ack-1");
}

TEST_F(PredictionGrpcTest, InvalidRequestsAreInvalidArgument) {
  auto stub = server_->Stub();
  auto call = [&](v1::PredictRequest req) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::PredictResult res;
    return stub->Predict(&ctx, req, &res);
  };
  auto base = MakeRequest("bad", 1, "I'm walking", Mode::kLevelGround);
  auto r = base;
  r.set_session_id("");
  EXPECT_EQ(call(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.set_command("");
  EXPECT_EQ(call(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.clear_grid();
  EXPECT_EQ(call(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.set_grid("\xff\xd8 corrupt jpeg");
  EXPECT_EQ(call(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.add_frames("x");
  EXPECT_EQ(call(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // both grid and frames
  r = base;
  r.set_backend("no-such-backend");
  const auto s = call(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("no-such-backend"), std::string::npos);
}

TEST_F(PredictionGrpcTest, ARequestWithoutASessionIdIsRefused) {
  auto stub = server_->Stub();
  auto req = MakeRequest("", 1, "I'm walking", Mode::kLevelGround);
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::PredictResult res;
  const grpc::Status s = stub->Predict(&ctx, req, &res);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("session_id is required"), std::string::npos) << s.error_message();

  // In a stream the event is answered with the error, and the stream goes on.
  grpc::ClientContext sctx;
  sctx.set_deadline(DeadlineIn(60));
  auto stream = stub->StreamPredict(&sctx);
  req.set_event_id("no-session");
  auto good = MakeRequest("stream-with-session", 2, "I'm walking", Mode::kLevelGround);
  good.set_event_id("with-session");
  ASSERT_TRUE(stream->Write(req));
  ASSERT_TRUE(stream->Write(good));
  stream->WritesDone();
  std::map<std::string, v1::PredictResult> out;
  v1::PredictResult one;
  while (stream->Read(&one)) out[one.event_id()] = one;
  EXPECT_TRUE(stream->Finish().ok());
  ASSERT_EQ(out.size(), 2u);
  ASSERT_TRUE(out["no-session"].has_error());
  EXPECT_EQ(out["no-session"].error().status(), "INVALID_ARGUMENT");
  EXPECT_NE(out["no-session"].error().message().find("session_id is required"), std::string::npos)
      << out["no-session"].error().message();
  EXPECT_FALSE(out["with-session"].has_error());
}

TEST_F(PredictionGrpcTest, AnImprobableGuardReplacementAsksForConfirmation) {
  // A confident construction-ladder ascent, then "I'm standing up" 5 s later:
  // standing up is not allowed on the ladder and the allowed modes (keep
  // climbing, climb down) are improbable for these frames and this command.
  auto stub = server_->Stub();
  auto predict = [&](const v1::PredictRequest& req) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::PredictResult res;
    const grpc::Status s = stub->Predict(&ctx, req, &res);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return res;
  };
  auto first =
      MakeRequest("confirm-grpc", 10, "I'm climbing this construction ladder.", Mode::kConstructionLadderUp);
  first.set_condition(v1::NO_MEM);
  const auto climb = predict(first);
  ASSERT_EQ(climb.perception().mode(), v1::CONSTRUCTION_LADDER_UP_CLIMBING)
      << climb.perception().chain_of_thought();
  ASSERT_GE(climb.perception().scores().confidence(), 0.5);
  auto second = MakeRequest("confirm-grpc", 15, "I'm standing up.", Mode::kStandingUp);
  second.set_condition(v1::NO_MEM);
  const auto r = predict(second);
  EXPECT_TRUE(r.guard().overridden());
  EXPECT_TRUE(r.guard().needs_confirmation());
  EXPECT_FALSE(r.guard().kept());
  EXPECT_EQ(r.guard().original_mode(), v1::STANDING_UP);
  EXPECT_EQ(r.guard().previous_mode(), v1::CONSTRUCTION_LADDER_UP_CLIMBING);
  // Level ground is forbidden on the ladder: the safest allowed mode, the descent.
  EXPECT_EQ(r.perception().mode(), v1::CONSTRUCTION_LADDER_DOWN_CLIMBING);
  // Its confidence is that mode's own probability.
  const auto& p = r.perception().mode_probabilities();
  ASSERT_EQ(p.size(), 12);
  EXPECT_DOUBLE_EQ(r.perception().scores().confidence(), p[ModeIndex(Mode::kConstructionLadderDown)]);
  EXPECT_LT(r.perception().scores().confidence(), 0.15);
  EXPECT_NE(r.guard().reason().find("needs confirmation"), std::string::npos) << r.guard().reason();
  EXPECT_NE(r.perception().chain_of_thought().find("Safety guard: "), std::string::npos);
}

TEST_F(PredictionGrpcTest, TimestampsGoingBackwardsAreRejected) {
  auto stub = server_->Stub();
  for (double t : {30.0, 20.0}) {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::PredictResult res;
    const auto s = stub->Predict(&ctx, MakeRequest("backwards", t, "I'm walking", Mode::kLevelGround), &res);
    if (t == 30.0) {
      ASSERT_TRUE(s.ok()) << s.error_message();
    } else {
      EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    }
  }
}

TEST_F(PredictionGrpcTest, OversizedRequestIsResourceExhausted) {
  auto stub = server_->Stub();
  auto req = MakeRequest("big", 1, "I'm walking", Mode::kLevelGround);
  req.set_grid(std::string(33u << 20, 'x'));  // over the 32 MiB default
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  v1::PredictResult res;
  EXPECT_EQ(stub->Predict(&ctx, req, &res).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST_F(PredictionGrpcTest, ExpiredDeadlineIsDeadlineExceeded) {
  auto stub = server_->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::microseconds(1));
  v1::PredictResult res;
  const auto s = stub->Predict(&ctx, MakeRequest("late", 1, "I'm walking", Mode::kLevelGround), &res);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST_F(PredictionGrpcTest, SessionCallsAndFeedback) {
  auto stub = server_->Stub();
  v1::PredictResult res;
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    auto req = MakeRequest("fb-1", 1, "I'm going down the stairs", Mode::kStairDescension);
    req.set_event_id("fb-event-1");
    ASSERT_TRUE(stub->Predict(&ctx, req, &res).ok());
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::FeedbackRequest req;
    req.set_event_id("fb-event-1");
    req.set_confirmed_mode(v1::STAIR_DESCENSION);
    v1::FeedbackResponse out;
    const auto s = stub->SubmitFeedback(&ctx, req, &out);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(out.confirmed_mode(), v1::STAIR_DESCENSION);
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::FeedbackRequest req;
    req.set_event_id("no-such-event");
    req.set_confirmed_mode_name("Stair Descension");
    v1::FeedbackResponse out;
    EXPECT_EQ(stub->SubmitFeedback(&ctx, req, &out).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::EndSessionRequest req;
    req.set_session_id("fb-1");
    v1::EndSessionResponse out;
    ASSERT_TRUE(stub->EndSession(&ctx, req, &out).ok());
    EXPECT_TRUE(out.existed());
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(10));
    v1::GetSessionRequest req;
    req.set_session_id("fb-1");
    v1::GetSessionResponse out;
    EXPECT_EQ(stub->GetSession(&ctx, req, &out).error_code(), grpc::StatusCode::NOT_FOUND);
  }
}

TEST_F(PredictionGrpcTest, HealthIsServingForTheServiceAndOverall) {
  EXPECT_EQ(HealthStatus(server_->grpc_address()), "SERVING");
  EXPECT_EQ(HealthStatus(server_->grpc_address(), "locomem.v1.PredictionService"), "SERVING");
}

TEST(PredictionGrpcShutdown, SigtermDrainsAnOpenStream) {
  auto server = PredictionServer::Start({});
  ASSERT_NE(server, nullptr);
  auto stub = server->Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  auto stream = stub->StreamPredict(&ctx);
  ASSERT_TRUE(stream->Write(MakeRequest("drain", 1, "I'm walking", Mode::kLevelGround)));
  v1::PredictResult res;
  ASSERT_TRUE(stream->Read(&res));
  ::kill(server->process().pid(), SIGTERM);
  // While draining: health reports NOT_SERVING (or the listener is already gone).
  EXPECT_TRUE(
      WaitUntil([&] { return HealthStatus(server->grpc_address()) != "SERVING"; }, std::chrono::seconds(20)));
  // The open stream is still served until the client closes it.
  const bool wrote = stream->Write(MakeRequest("drain", 2, "I'm walking", Mode::kLevelGround));
  if (wrote) {
    stream->WritesDone();
    while (stream->Read(&res)) {
    }
  }
  stream->Finish();
  const auto code = server->process().Wait(std::chrono::seconds(30));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << server->process().Log();
}

}  // namespace
}  // namespace locomem::testing
