// The REST gateway of the real locomem-prediction binary: JSON and multipart
// predictions, sessions, feedback, health, metrics and every error path with
// its status and the one JSON error shape.
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "locomem/prediction/rest_values.h"
#include "locomem/text.h"
#include "prediction_test_util.h"

namespace locomem::testing {
namespace {

using nlohmann::json;

class PredictionRestTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = PredictionServer::Start({}).release(); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->http_port());
    client_->set_read_timeout(60, 0);
    client_->set_write_timeout(60, 0);
  }

  static json Body(const httplib::Result& r) { return json::parse(r->body, nullptr, false); }

  // Asserts the one error shape and returns its message.
  static std::string ExpectError(const httplib::Result& r, int http, const std::string& status) {
    EXPECT_TRUE(r) << "no response";
    if (!r) return "";
    EXPECT_EQ(r->status, http) << r->body;
    const json b = Body(r);
    EXPECT_TRUE(b.contains("error")) << r->body;
    if (!b.contains("error")) return "";
    EXPECT_EQ(b["error"]["code"], http);
    EXPECT_EQ(b["error"]["status"], status);
    EXPECT_TRUE(b["error"]["message"].is_string());
    return b["error"]["message"].get<std::string>();
  }

  json PredictBody(const std::string& session, double t) {
    return {{"session_id", session},
            {"command", "I'm walking forward"},
            {"timestamp", t},
            {"grid", locomem::text::Base64Encode(SyntheticGridJpeg(Mode::kLevelGround))}};
  }

  static PredictionServer* server_;
  std::unique_ptr<httplib::Client> client_;
};
PredictionServer* PredictionRestTest::server_ = nullptr;

TEST_F(PredictionRestTest, JsonPredictUsesTheProtobufJsonMapping) {
  auto r = client_->Post("/v1/predict", PredictBody("rest-json", 12.5).dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json b = Body(r);
  EXPECT_EQ(b["sessionId"], "rest-json");
  EXPECT_TRUE(b["perception"]["modeName"].is_string());
  EXPECT_TRUE(b["perception"]["chainOfThought"].is_string());
  EXPECT_TRUE(b["perception"]["scores"]["confidence"].is_number());
  EXPECT_EQ(b["backend"], "local");
  EXPECT_EQ(b["degraded"], false);
  EXPECT_EQ(b["timestamp"], 12.5);
  EXPECT_EQ(r->get_header_value("X-Request-Id"), b["requestId"]);
}

TEST_F(PredictionRestTest, Rfc3339TimestampsAndNineFrames) {
  json body = PredictBody("rest-frames", 0);
  body.erase("grid");
  body["timestamp"] = "2026-03-01T08:15:30.250Z";
  body["frames"] = json::array();
  for (const auto& f : SyntheticFramesPng(Mode::kLevelGround))
    body["frames"].push_back(locomem::text::Base64Encode(f));
  auto r = client_->Post("/v1/predict", body.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_DOUBLE_EQ(Body(r)["timestamp"].get<double>(), 1772352930.25);
}

TEST_F(PredictionRestTest, MultipartWithAGridFile) {
  httplib::MultipartFormDataItems items = {
      {"grid", SyntheticGridJpeg(Mode::kStairAscension), "frames.jpg", "image/jpeg"},
      {"command", "I'm going up the stairs", "", ""},
      {"session_id", "rest-multipart", "", ""},
      {"timestamp", "3.5", "", ""}};
  auto r = client_->Post("/v1/predict", items);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Body(r)["sessionId"], "rest-multipart");
}

TEST_F(PredictionRestTest, MultipartWithNumberedFrames) {
  httplib::MultipartFormDataItems items = {{"command", "I'm walking", "", ""},
                                           {"session_id", "rest-numbered", "", ""}};
  const auto frames = SyntheticFramesPng(Mode::kLevelGround);
  for (int i = 0; i < 9; ++i)
    items.push_back(
        {"frame" + std::to_string(i + 1), frames[static_cast<std::size_t>(i)], "f.png", "image/png"});
  auto r = client_->Post("/v1/predict", items);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Body(r)["sessionId"], "rest-numbered");
}

TEST_F(PredictionRestTest, ARequestWithoutASessionIdIsRefused) {
  // JSON: no shared "default" session any more.
  json b = PredictBody("unused", 1);
  b.erase("session_id");
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT")
                .find("session_id is required"),
            std::string::npos);
  b["session_id"] = "";
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT")
                .find("session_id is required"),
            std::string::npos);
  // Multipart.
  httplib::MultipartFormDataItems items = {
      {"grid", SyntheticGridJpeg(Mode::kLevelGround), "frames.jpg", "image/jpeg"},
      {"command", "I'm walking", "", ""},
      {"timestamp", "3.5", "", ""}};
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", items), 400, "INVALID_ARGUMENT")
                .find("session_id is required"),
            std::string::npos);
}

TEST_F(PredictionRestTest, AnImprobableGuardReplacementAsksForConfirmation) {
  // NoMem: the guard judges against the session's own record.
  auto post = [this](double t, const std::string& command, Mode frames) {
    json body = PredictBody("confirm-rest", t);
    body["command"] = command;
    body["grid"] = locomem::text::Base64Encode(SyntheticGridJpeg(frames));
    body["condition"] = "NO_MEM";
    return client_->Post("/v1/predict", body.dump(), "application/json");
  };
  auto c = post(10, "I'm climbing this construction ladder.", Mode::kConstructionLadderUp);
  ASSERT_TRUE(c);
  ASSERT_EQ(c->status, 200) << c->body;
  ASSERT_EQ(Body(c)["perception"]["mode"], "CONSTRUCTION_LADDER_UP_CLIMBING") << c->body;
  auto r = post(15, "I'm standing up.", Mode::kStandingUp);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json b = Body(r);
  EXPECT_EQ(b["guard"]["needsConfirmation"], true) << r->body;
  EXPECT_EQ(b["guard"]["overridden"], true);
  EXPECT_EQ(b["guard"]["kept"], false);
  EXPECT_EQ(b["guard"]["originalMode"], "STANDING_UP");
  EXPECT_EQ(b["guard"]["previousMode"], "CONSTRUCTION_LADDER_UP_CLIMBING");
  EXPECT_EQ(b["perception"]["mode"], "CONSTRUCTION_LADDER_DOWN_CLIMBING");
  EXPECT_DOUBLE_EQ(
      b["perception"]["scores"]["confidence"].get<double>(),
      b["perception"]["modeProbabilities"][static_cast<std::size_t>(ModeIndex(Mode::kConstructionLadderDown))]
          .get<double>());
  EXPECT_NE(b["perception"]["chainOfThought"].get<std::string>().find("needs confirmation"),
            std::string::npos);
  // An ordinary result says needsConfirmation false (the field is always present).
  auto plain = client_->Post("/v1/predict", PredictBody("confirm-rest-plain", 1).dump(), "application/json");
  ASSERT_TRUE(plain);
  ASSERT_EQ(plain->status, 200) << plain->body;
  EXPECT_EQ(Body(plain)["guard"]["needsConfirmation"], false);
}

TEST_F(PredictionRestTest, ErrorPathsHaveTheirStatusAndShape) {
  // Bad JSON.
  ExpectError(client_->Post("/v1/predict", "{not json", "application/json"), 400, "INVALID_ARGUMENT");
  // Missing command.
  json b = PredictBody("err", 1);
  b.erase("command");
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT")
                .find("command"),
            std::string::npos);
  // Missing image.
  b = PredictBody("err", 1);
  b.erase("grid");
  ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT");
  // Bad base64.
  b = PredictBody("err", 1);
  b["grid"] = "###not-base64###";
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT")
                .find("base64"),
            std::string::npos);
  // Corrupt image (valid base64, not an image).
  b = PredictBody("err", 1);
  b["grid"] = locomem::text::Base64Encode("this is not a jpeg at all, just text bytes");
  ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT");
  // Wrong types.
  b = PredictBody("err", 1);
  b["command"] = 42;
  ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT");
  b = PredictBody("err", 1);
  b["timestamp"] = true;
  ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT");
  // Unknown field.
  b = PredictBody("err", 1);
  b["colour"] = "red";
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT")
                .find("colour"),
            std::string::npos);
  // Wrong frame count.
  b = PredictBody("err", 1);
  b.erase("grid");
  b["frames"] = json::array({locomem::text::Base64Encode(SyntheticGridJpeg(Mode::kLevelGround))});
  ExpectError(client_->Post("/v1/predict", b.dump(), "application/json"), 400, "INVALID_ARGUMENT");
  // Unsupported media type.
  EXPECT_NE(ExpectError(client_->Post("/v1/predict", "hello", "text/plain"), 415, "INVALID_ARGUMENT")
                .find("unsupported Content-Type 'text/plain'"),
            std::string::npos);
  // Unknown session.
  ExpectError(client_->Get("/v1/sessions/never-seen"), 404, "NOT_FOUND");
  // Unknown route.
  ExpectError(client_->Get("/v1/nothing-here"), 404, "NOT_FOUND");
  // Feedback errors.
  ExpectError(client_->Post("/v1/feedback", R"({"event_id":"x"})", "application/json"), 400,
              "INVALID_ARGUMENT");
  ExpectError(
      client_->Post("/v1/feedback", R"({"event_id":"x","confirmed_mode":"FLYING"})", "application/json"), 400,
      "INVALID_ARGUMENT");
  ExpectError(client_->Post("/v1/feedback", R"({"event_id":"unknown","confirmed_mode":"STAIR_ASCENSION"})",
                            "application/json"),
              404, "NOT_FOUND");
}

TEST_F(PredictionRestTest, OversizedBodyIs413) {
  const std::string big(33u << 20, 'a');  // over the 32 MiB default
  auto r = client_->Post("/v1/predict", big, "application/json");
  ExpectError(r, 413, "RESOURCE_EXHAUSTED");
  ASSERT_TRUE(r);
  EXPECT_EQ(Body(r)["error"]["reason"], "PAYLOAD_TOO_LARGE") << r->body;
  EXPECT_EQ(r->get_header_value("X-Locomem-Status"), "RESOURCE_EXHAUSTED");
}

// Every error the gateway itself (and httplib under it) answers has the one
// body: "code" is the HTTP status, "status" the canonical code (also in
// X-Locomem-Status), and "reason" names why the status is not the code's own
// (413: OversizedBodyIs413).
TEST_F(PredictionRestTest, EveryGatewayErrorHasTheOneBodyAndItsReason) {
  struct Case {
    const char* name;
    httplib::Result result;
    int http;
    const char* status;
    const char* reason;  // "" = none
  };
  httplib::Headers bad_range = {{"Range", "bytes=zz"}};
  std::vector<Case> cases;
  cases.push_back({"malformed json", client_->Post("/v1/predict", "{bad", "application/json"), 400,
                   "INVALID_ARGUMENT", ""});
  cases.push_back({"malformed multipart",
                   client_->Post("/v1/predict", "--x\r\nbroken", "multipart/form-data; boundary=y"), 400,
                   "INVALID_ARGUMENT", ""});
  cases.push_back({"no route", client_->Get("/v1/nothing-here"), 404, "NOT_FOUND", ""});
  cases.push_back({"unknown session", client_->Get("/v1/sessions/never-seen-2"), 404, "NOT_FOUND", ""});
  cases.push_back({"uri too long", client_->Get("/v1/sessions/" + std::string(9000, 'a')), 414,
                   "INVALID_ARGUMENT", "URI_TOO_LONG"});
  cases.push_back({"unsupported media type", client_->Post("/v1/predict", "hello", "text/plain"), 415,
                   "INVALID_ARGUMENT", "UNSUPPORTED_MEDIA_TYPE"});
  cases.push_back({"bad range", client_->Get("/v1/sessions/never-seen-3", bad_range), 416, "INVALID_ARGUMENT",
                   "RANGE_NOT_SATISFIABLE"});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ExpectError(c.result, c.http, c.status);
    if (!c.result) continue;
    EXPECT_EQ(c.result->get_header_value("X-Locomem-Status"), c.status);
    const json b = Body(c.result);
    if (!b.contains("error")) continue;
    if (*c.reason == '\0') {
      EXPECT_FALSE(b["error"].contains("reason")) << c.result->body;
    } else {
      EXPECT_EQ(b["error"]["reason"], c.reason) << c.result->body;
    }
  }
}

TEST_F(PredictionRestTest, SessionsAndFeedbackRoundTrip) {
  json body = PredictBody("rest-session", 40);
  body["event_id"] = "rest-evt-1";
  auto r = client_->Post("/v1/predict", body.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  auto g = client_->Get("/v1/sessions/rest-session");
  ASSERT_TRUE(g);
  ASSERT_EQ(g->status, 200) << g->body;
  EXPECT_EQ(Body(g)["entries"].size(), 1u);
  EXPECT_EQ(Body(g)["entries"][0]["eventId"], "rest-evt-1");
  auto f =
      client_->Post("/v1/feedback", R"({"event_id":"rest-evt-1","confirmed_mode":"Level-Ground Navigation"})",
                    "application/json");
  ASSERT_TRUE(f);
  ASSERT_EQ(f->status, 200) << f->body;
  EXPECT_EQ(Body(f)["confirmedMode"], "LEVEL_GROUND_NAVIGATION");
  auto d = client_->Delete("/v1/sessions/rest-session");
  ASSERT_TRUE(d);
  ASSERT_EQ(d->status, 200) << d->body;
  EXPECT_EQ(Body(d)["existed"], true);
  ExpectError(client_->Get("/v1/sessions/rest-session"), 404, "NOT_FOUND");
}

TEST_F(PredictionRestTest, HealthReadinessAndMetrics) {
  auto h = client_->Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  auto ready = client_->Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200);
  EXPECT_EQ(Body(ready)["status"], "serving");
  ASSERT_EQ(client_->Post("/v1/predict", PredictBody("rest-metrics", 1).dump(), "application/json")->status,
            200);
  client_->Post("/v1/predict", "{bad", "application/json");
  // Errors are counted by the access logger, which httplib runs after the
  // response was written: poll until the refused request has been counted.
  const std::string error_line = "locomem_errors_total{code=\"INVALID_ARGUMENT\",transport=\"http\"}";
  std::string text;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  do {
    auto m = client_->Get("/metrics");
    ASSERT_TRUE(m);
    ASSERT_EQ(m->status, 200);
    text = m->body;
    if (text.find(error_line) != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < until);
  EXPECT_NE(text.find("locomem_http_request_duration_seconds_bucket{"), std::string::npos);
  EXPECT_NE(text.find("route=\"/v1/predict\""), std::string::npos);
  EXPECT_NE(text.find("locomem_pipeline_stage_duration_seconds_bucket{"), std::string::npos);
  EXPECT_NE(text.find("stage=\"perceive\""), std::string::npos);
  EXPECT_NE(text.find("locomem_predictions_total"), std::string::npos);
  EXPECT_NE(text.find("locomem_degraded_predictions_total"), std::string::npos);
  EXPECT_NE(text.find("locomem_errors_total{code=\"INVALID_ARGUMENT\",transport=\"http\"}"),
            std::string::npos)
      << text.substr(0, 2000);
  EXPECT_EQ(text.find("rest-metrics"), std::string::npos) << "session ids must never be labels";
}

}  // namespace
}  // namespace locomem::testing
