// One site's gateway token against another site's data: feedback on a
// foreign event, foreign event ids, retrieved memories of other sessions,
// foreign and malformed namespaces. Real binaries, docs/SECURITY.md's tokens.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

std::string ErrorMessage(const httplib::Result& r) {
  if (!r) return "<no response>";
  try {
    return nlohmann::json::parse(r->body)["error"]["message"].get<std::string>();
  } catch (const std::exception&) {
    return "<not the JSON error shape: " + r->body.substr(0, 200) + ">";
  }
}

v1::FeedbackRequest FeedbackFor(const std::string& event_id, const std::string& session = "") {
  v1::FeedbackRequest f;
  f.set_event_id(event_id);
  f.set_session_id(session);
  f.set_confirmed_mode(v1::SITTING_DOWN);
  return f;
}

// Every event is refined, so that results carry retrieved memories.
class TenantIsolation : public EveryEventRefined {};

TEST_F(TenantIsolation, FeedbackOnAnotherSitesEventIsNotFoundAndChangesNothing) {
  ASSERT_TRUE(d_->Predict(Caller::kSiteB, Deployment::Event("site-b-9", "site-b", "evt-b-1")).ok());
  const auto before = d_->LtmEvent("evt-b-1");
  ASSERT_TRUE(before);
  ASSERT_EQ(before->session_id(), "site-b-9");

  // REST, with and without a session of its own: the same answer as an id that does not exist.
  const std::string body = R"({"event_id":"evt-b-1","confirmed_mode":"Sitting Down"})";
  const auto foreign = d_->Rest(Caller::kSiteA, "POST", "/v1/feedback", body);
  const auto foreign_own_session = d_->Rest(Caller::kSiteA, "POST", "/v1/feedback",
                                            R"({"event_id":"evt-b-1","session_id":"site-a-1",)"
                                            R"("confirmed_mode":"Sitting Down"})");
  const auto missing = d_->Rest(Caller::kSiteA, "POST", "/v1/feedback",
                                R"({"event_id":"evt-none","confirmed_mode":"Sitting Down"})");
  ASSERT_TRUE(foreign && foreign_own_session && missing);
  EXPECT_EQ(foreign->status, 404) << foreign->body;
  EXPECT_EQ(foreign_own_session->status, 404) << foreign_own_session->body;
  EXPECT_EQ(missing->status, 404) << missing->body;
  EXPECT_EQ(ErrorMessage(foreign), "no LTM event with id 'evt-b-1'");
  EXPECT_EQ(ErrorMessage(missing), "no LTM event with id 'evt-none'");
  EXPECT_EQ(foreign->body.find("site-b"), std::string::npos) << foreign->body;

  // gRPC SubmitFeedback: NOT_FOUND with the same message.
  const grpc::Status g = d_->Feedback(Caller::kSiteA, FeedbackFor("evt-b-1", "site-a-1"));
  EXPECT_EQ(g.error_code(), StatusCode::NOT_FOUND);
  EXPECT_EQ(g.error_message(), "no LTM event with id 'evt-b-1'");

  const auto after = d_->LtmEvent("evt-b-1");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->confirmed_mode(), v1::LOCOMOTION_MODE_UNSPECIFIED)
      << "a foreign token relabelled the event";
  EXPECT_EQ(after->category(), before->category());

  // Its own site may label it; naming another session than the event's is NOT_FOUND even then.
  EXPECT_EQ(d_->Feedback(Caller::kSiteB, FeedbackFor("evt-b-1", "site-b-8")).error_code(),
            StatusCode::NOT_FOUND);
  EXPECT_TRUE(d_->Feedback(Caller::kSiteB, FeedbackFor("evt-b-1", "site-b-9")).ok());
  EXPECT_EQ(d_->LtmEvent("evt-b-1")->confirmed_mode(), v1::SITTING_DOWN);
}

TEST_F(TenantIsolation, AForeignEventIdConflictsWithoutNamingItsOwner) {
  ASSERT_TRUE(d_->Predict(Caller::kSiteB, Deployment::Event("site-b-9", "site-b", "shared-id")).ok());
  ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "own-id")).ok());
  const grpc::Status foreign =
      d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "shared-id", 1));
  const grpc::Status own = d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "own-id", 2));
  EXPECT_EQ(foreign.error_code(), StatusCode::ALREADY_EXISTS) << foreign.error_message();
  EXPECT_EQ(own.error_code(), StatusCode::ALREADY_EXISTS) << own.error_message();
  EXPECT_EQ(foreign.error_message().find("site-b"), std::string::npos) << foreign.error_message();
  // The same words whoever holds the id.
  std::string generic = foreign.error_message();
  generic.replace(generic.find("shared-id"), 9, "own-id");
  EXPECT_EQ(generic, own.error_message());
  EXPECT_EQ(d_->LtmEvent("shared-id")->session_id(), "site-b-9");
}

TEST_F(TenantIsolation, RetrievedMemoriesOfAnotherSiteAreRedacted) {
  // Site B's events in the namespace both sites share, then site A's own.
  for (int i = 0; i < 3; ++i) {
    v1::PredictRequest e = Deployment::Event("site-b-9", "shared", "b-" + std::to_string(i), i);
    e.set_command("site b secret command number " + std::to_string(i));
    ASSERT_TRUE(d_->Predict(Caller::kSiteB, e).ok());
  }
  ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "shared", "a-0")).ok());
  v1::PredictResult r;
  ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "shared", "a-1", 1), &r).ok());
  ASSERT_TRUE(r.refined());
  ASSERT_GE(r.retrieved_size(), 2);
  int foreign = 0, own = 0;
  for (const auto& hit : r.retrieved()) {
    if (hit.event().id() == "a-0") {
      ++own;
      EXPECT_EQ(hit.event().session_id(), "site-a-1");
      continue;
    }
    ++foreign;
    EXPECT_EQ(hit.event().id(), "");
    EXPECT_EQ(hit.event().session_id(), "");
    EXPECT_EQ(hit.event().command(), "(an event of another session)");
    EXPECT_EQ(hit.event().summary(), "(an event of another session)");
    EXPECT_NE(hit.event().mode(), v1::LOCOMOTION_MODE_UNSPECIFIED) << "the mode still counts as evidence";
  }
  EXPECT_EQ(own, 1);
  EXPECT_GE(foreign, 1);
  std::string printed;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(r, &printed).ok());
  EXPECT_EQ(printed.find("site b secret"), std::string::npos) << "another site's command reached site A";
  EXPECT_EQ(printed.find("site-b-9"), std::string::npos);

  // The ops token reads everything.
  v1::PredictResult admin;
  ASSERT_TRUE(d_->Predict(Caller::kOps, Deployment::Event("site-a-1", "shared", "a-2", 2), &admin).ok());
  bool saw_b = false;
  for (const auto& hit : admin.retrieved()) saw_b |= hit.event().session_id() == "site-b-9";
  EXPECT_TRUE(saw_b);
}

}  // namespace
}  // namespace locomem::testing
