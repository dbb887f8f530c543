// Request shapes a hostile client may try: foreign and malformed namespaces,
// media types, duplicate JSON keys and form fields, a per-request LLM backend
// that the server has no LLM for.
#include <gtest/gtest.h>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

class InputRules : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = Deployment::Start();
    ASSERT_TRUE(d_);
  }
  static std::string Body(const std::string& fields) {
    return "{" + fields + R"(,"command":"walk straight ahead","grid":")" +
           Base64(GridJpeg(Mode::kLevelGround)) + "\"}";
  }
  void ExpectNothingStored(const std::string& what) {
    EXPECT_TRUE(d_->StmSessions().empty()) << what << " wrote STM";
    EXPECT_TRUE(d_->LtmCounts().empty()) << what << " wrote LTM";
  }
  std::unique_ptr<Deployment> d_;
};

TEST_F(InputRules, NamespacesFollowTheSessionIdRulesAndTheTokensScope) {
  struct Case {
    std::string name, ns;
    StatusCode code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"10,000 characters", std::string(10000, 'n'), StatusCode::INVALID_ARGUMENT,
       "namespace is 10000 bytes"},
      {"NUL", std::string("site-a\0x", 8), StatusCode::INVALID_ARGUMENT, "namespace contains a character"},
      {"SQL", "site-a'; DROP TABLE events; --", StatusCode::INVALID_ARGUMENT,
       "namespace contains a character"},
      {"another site's", "site-b", StatusCode::PERMISSION_DENIED, "may not use namespace 'site-b'"},
      {"the server default", "", StatusCode::PERMISSION_DENIED, "may not use namespace 'default'"},
  };
  for (const auto& c : cases) {
    const grpc::Status s = d_->Predict(Caller::kSiteA, Deployment::Event("site-a-n", c.ns));
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(c.message), std::string::npos) << c.name << ": " << s.error_message();
  }
  const auto rest = d_->Rest(Caller::kSiteA, "POST", "/v1/predict",
                             Body(R"("session_id":"site-a-n","namespace":"site-b")"));
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 403) << rest->body;
  ExpectNothingStored("a refused namespace");
  EXPECT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-n", "site-a")).ok());
  EXPECT_TRUE(d_->Predict(Caller::kOps, Deployment::Event("site-a-n", "", "", 1)).ok()) << "admins use any";
}

TEST_F(InputRules, MediaTypesAreCaseInsensitiveAndCheckedWithTheirParameters) {
  const std::string body = Body(R"("session_id":"site-a-c","namespace":"site-a")");
  struct Case {
    std::string content_type;
    int status;
  };
  const std::vector<Case> cases = {
      {"APPLICATION/JSON", 200},
      {"Application/Json; Charset=\"UTF-8\"", 200},
      {"application/json; charset=utf-8", 200},
      {"application/jsonx", 415},
      {"application/json; charset=utf-16", 415},
      {"application/json; version=2", 415},
      {"", 415},
      {"text/plain", 415},
  };
  int ok = 0;
  for (const auto& c : cases) {
    // Each accepted one needs a later timestamp than the last: the server's clock is the default.
    const auto r = d_->Rest(Caller::kSiteA, "POST", "/v1/predict", body, c.content_type);
    ASSERT_TRUE(r) << c.content_type;
    EXPECT_EQ(r->status, c.status) << "'" << c.content_type << "': " << r->body;
    if (c.status == 415) {
      EXPECT_NE(r->body.find("send application/json or multipart/form-data"), std::string::npos) << r->body;
    } else {
      ++ok;
    }
  }
  EXPECT_EQ(d_->StmSessions()["site-a-c"].entries, ok);
  // A small form-urlencoded body is an unsupported type, not an oversized body.
  const auto form = d_->Rest(Caller::kSiteA, "POST", "/v1/predict", std::string(9000, 'a'),
                             "application/x-www-form-urlencoded");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 415) << form->body;
  EXPECT_EQ(form->body.find("larger than"), std::string::npos) << form->body;
  // Feedback takes JSON only.
  const auto fb = d_->Rest(Caller::kSiteA, "POST", "/v1/feedback", R"({"event_id":"x","confirmed_mode":1})",
                           "multipart/form-data; boundary=x");
  ASSERT_TRUE(fb);
  EXPECT_EQ(fb->status, 415) << fb->body;
  EXPECT_NE(fb->body.find("send application/json"), std::string::npos) << fb->body;
}

TEST_F(InputRules, DuplicateKeysAndFieldsAreRefusedNamingThem) {
  const auto json_dup =
      d_->Rest(Caller::kSiteA, "POST", "/v1/predict",
               Body(R"("session_id":"site-a-d","namespace":"site-a","session_id":"site-a-e")"));
  ASSERT_TRUE(json_dup);
  EXPECT_EQ(json_dup->status, 400) << json_dup->body;
  EXPECT_NE(json_dup->body.find("key 'session_id' more than once"), std::string::npos) << json_dup->body;

  const auto alias_dup =
      d_->Rest(Caller::kSiteA, "POST", "/v1/predict",
               Body(R"("session_id":"site-a-d","namespace":"site-a","sessionId":"site-a-e")"));
  ASSERT_TRUE(alias_dup);
  EXPECT_EQ(alias_dup->status, 400) << alias_dup->body;
  EXPECT_NE(alias_dup->body.find("'session_id' is given more than once"), std::string::npos)
      << alias_dup->body;

  const auto feedback_dup = d_->Rest(Caller::kSiteA, "POST", "/v1/feedback",
                                     R"({"event_id":"a","event_id":"b","confirmed_mode":"Sitting Down"})");
  ASSERT_TRUE(feedback_dup);
  EXPECT_EQ(feedback_dup->status, 400) << feedback_dup->body;
  EXPECT_NE(feedback_dup->body.find("'event_id'"), std::string::npos) << feedback_dup->body;

  auto part = [](const std::string& name, const std::string& value) {
    return "--B\r\nContent-Disposition: form-data; name=\"" + name + "\"\r\n\r\n" + value + "\r\n";
  };
  const std::string form = part("session_id", "site-a-d") + part("namespace", "site-a") +
                           part("command", "walk") + part("command", "climb") +
                           "--B\r\nContent-Disposition: form-data; name=\"grid\"; filename=\"g.jpg\"\r\n"
                           "Content-Type: image/jpeg\r\n\r\n" +
                           GridJpeg(Mode::kLevelGround) + "\r\n--B--\r\n";
  const auto form_dup =
      d_->Rest(Caller::kSiteA, "POST", "/v1/predict", form, "multipart/form-data; boundary=B");
  ASSERT_TRUE(form_dup);
  EXPECT_EQ(form_dup->status, 400) << form_dup->body;
  EXPECT_NE(form_dup->body.find("form field 'command' is given more than once"), std::string::npos)
      << form_dup->body;
  ExpectNothingStored("a duplicate field");
}

TEST_F(InputRules, AnLlmBackendWithoutAnLlmIsAFailedPrecondition) {
  v1::PredictRequest r = Deployment::Event("site-a-l", "site-a");
  r.set_backend("openai");
  const grpc::Status s = d_->Predict(Caller::kSiteA, r);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_NE(s.error_message().find("agent.llm.api_key"), std::string::npos) << s.error_message();
  const auto rest = d_->Rest(Caller::kSiteA, "POST", "/v1/predict",
                             Body(R"("session_id":"site-a-l","namespace":"site-a","backend":"openai")"));
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 400) << rest->body;
  EXPECT_NE(rest->body.find("FAILED_PRECONDITION"), std::string::npos) << rest->body;
  ExpectNothingStored("a refused backend");
  EXPECT_EQ(d_->prediction().Log().find("api.openai.com"), std::string::npos)
      << "the service tried to reach the public LLM:\n"
      << d_->prediction().Log();
}

}  // namespace
}  // namespace locomem::testing
