// Absurd capture times: far-future numbers and dates (gRPC, JSON, multipart),
// impossible dates, old live events, replays without the role for them, and
// maintenance after an event from the future reached the store.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

class Timestamps : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = Deployment::Start();
    ASSERT_TRUE(d_);
  }
  /// A JSON predict body for site A with `timestamp` spelled as given.
  static std::string Json(const std::string& timestamp_json, const std::string& extra = "") {
    return R"({"session_id":"site-a-t","namespace":"site-a","timestamp":)" + timestamp_json + extra +
           R"(,"command":"walk straight ahead","grid":")" + Base64(GridJpeg(Mode::kLevelGround)) + "\"}";
  }
  static std::string Multipart(const std::string& timestamp) {
    return "--B\r\nContent-Disposition: form-data; name=\"session_id\"\r\n\r\nsite-a-t\r\n"
           "--B\r\nContent-Disposition: form-data; name=\"namespace\"\r\n\r\nsite-a\r\n"
           "--B\r\nContent-Disposition: form-data; name=\"command\"\r\n\r\nwalk straight ahead\r\n"
           "--B\r\nContent-Disposition: form-data; name=\"timestamp\"\r\n\r\n" +
           timestamp +
           "\r\n--B\r\nContent-Disposition: form-data; name=\"grid\"; filename=\"g.jpg\"\r\n"
           "Content-Type: image/jpeg\r\n\r\n" +
           GridJpeg(Mode::kLevelGround) + "\r\n--B--\r\n";
  }
  void ExpectNothingStored(const std::string& what) {
    EXPECT_TRUE(d_->StmSessions().empty()) << what << " wrote STM";
    EXPECT_TRUE(d_->LtmCounts().empty()) << what << " wrote LTM";
  }
  std::unique_ptr<Deployment> d_;
};

TEST_F(Timestamps, FutureTimesAndImpossibleDatesAreRefusedOnEveryEncoding) {
  v1::PredictRequest huge = Deployment::Event("site-a-t", "site-a");
  huge.set_timestamp(1.79e308);
  const grpc::Status g = d_->Predict(Caller::kSiteA, huge);
  EXPECT_EQ(g.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(g.error_message().find("server.max_clock_skew_seconds"), std::string::npos) << g.error_message();

  struct Case {
    std::string name, body, content_type, message;
  };
  const std::vector<Case> cases = {
      {"json number 1.79e308", Json("1.79e308"), "application/json", "ahead of the server clock"},
      {"json year 9999", Json(R"("9999-12-31T23:59:59Z")"), "application/json", "ahead of the server clock"},
      {"json one hour ahead", Json(std::to_string(UnixNow() + 3600)), "application/json",
       "ahead of the server clock"},
      {"json 2026-02-30", Json(R"("2026-02-30T10:00:00Z")"), "application/json",
       "is neither seconds nor an RFC 3339 time"},
      {"json 2025-04-31", Json(R"("2025-04-31T10:00:00Z")"), "application/json",
       "is neither seconds nor an RFC 3339 time"},
      {"multipart 1.79e308", Multipart("1.79e308"), "multipart/form-data; boundary=B",
       "ahead of the server clock"},
      {"multipart year 9999", Multipart("9999-01-01T00:00:00Z"), "multipart/form-data; boundary=B",
       "ahead of the server clock"},
  };
  for (const auto& c : cases) {
    const auto r = d_->Rest(Caller::kSiteA, "POST", "/v1/predict", c.body, c.content_type);
    ASSERT_TRUE(r) << c.name;
    EXPECT_EQ(r->status, 400) << c.name << ": " << r->body;
    EXPECT_NE(r->body.find(c.message), std::string::npos) << c.name << ": " << r->body;
  }
  ExpectNothingStored("a refused timestamp");

  // Within the skew (a gateway clock a minute ahead) is fine.
  EXPECT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-t", "site-a", "", 60)).ok());
}

TEST_F(Timestamps, OldLiveEventsAreRefusedAndOnlyAdminsReplay) {
  v1::PredictRequest old = Deployment::Event("site-a-r", "site-a", "", -2 * 86400.0);
  grpc::Status s = d_->Predict(Caller::kSiteA, old);
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("server.max_event_age_seconds"), std::string::npos) << s.error_message();

  v1::PredictRequest recording = Deployment::Event("site-a-r", "site-a");
  recording.set_timestamp(3600.5);  // 01:00:00.5 into a recording
  recording.set_replay(true);
  s = d_->Predict(Caller::kSiteA, recording);
  EXPECT_EQ(s.error_code(), StatusCode::PERMISSION_DENIED) << s.error_message();
  const auto rest = d_->Rest(Caller::kSiteA, "POST", "/v1/predict", Json("3600.5", R"(,"replay":true)"));
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 403) << rest->body;
  ExpectNothingStored("a refused replay");

  v1::PredictResult r;
  s = d_->Predict(Caller::kOps, recording, &r);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_DOUBLE_EQ(r.timestamp(), 3600.5);
  // A replay still cannot come from the future.
  recording.set_timestamp(UnixNow() + 3600);
  EXPECT_EQ(d_->Predict(Caller::kOps, recording).error_code(), StatusCode::INVALID_ARGUMENT);
}

TEST_F(Timestamps, MaintenanceIsNotAgedByOneEventFromTheFuture) {
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(d_->Predict(Caller::kSiteA,
                            Deployment::Event("site-a-m", "site-a", "m-" + std::to_string(i), -60.0 + i))
                    .ok());
  }
  // An event stamped ten years ahead reaches the store through the memory
  // service's admin API (or was stored before the clock bound existed).
  auto stored = d_->LtmEvent("m-0");
  ASSERT_TRUE(stored);
  v1::LtmEvent future = *stored;
  future.set_id("from-the-future");
  future.set_timestamp(UnixNow() + 10 * 365 * 86400.0);
  future.set_last_reinforced(future.timestamp());
  {
    auto ctx = CallContext(kOpsToken);
    v1::AddLtmEventRequest req;
    *req.mutable_event() = future;
    v1::AddLtmEventResponse resp;
    ASSERT_TRUE(d_->MemoryStub()->AddLtmEvent(ctx.get(), req, &resp).ok());
  }
  ASSERT_EQ(d_->LtmCounts()["site-a"], 31);
  const auto report = d_->Maintain();
  EXPECT_EQ(report.pruned(), 0) << "maintenance took the future event's time as now";
  EXPECT_EQ(d_->LtmCounts()["site-a"], 31);
  // The session goes on with real events.
  EXPECT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-m", "site-a", "m-next", 0)).ok());
}

}  // namespace
}  // namespace locomem::testing
