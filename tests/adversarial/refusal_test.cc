// A refused call changes nothing: an event whose id is taken leaves STM (its
// own session's and another session's) and the held event's access count as
// they were, and /metrics says nothing is pending once the service is idle.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

// Every event is refined: the refinement's LTM query would reinforce hits.
class Refusals : public EveryEventRefined {};

TEST_F(Refusals, ADuplicateEventIdWritesNeitherStmNorLtm) {
  ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "dup-1")).ok());
  ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "other-1", 1)).ok());
  const auto stm_before = d_->StmSessions();
  ASSERT_EQ(stm_before.at("site-a-1").entries, 2);
  const auto held_before = d_->LtmEvent("dup-1");
  ASSERT_TRUE(held_before);

  // The same id again: in its own session, in another session, over gRPC and REST.
  const grpc::Status own = d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "dup-1", 2));
  const grpc::Status other = d_->Predict(Caller::kSiteA, Deployment::Event("site-a-2", "site-a", "dup-1", 2));
  EXPECT_EQ(own.error_code(), StatusCode::ALREADY_EXISTS) << own.error_message();
  EXPECT_EQ(other.error_code(), StatusCode::ALREADY_EXISTS) << other.error_message();
  const std::string body = R"({"session_id":"site-a-3","namespace":"site-a","event_id":"dup-1",)"
                           R"("command":"walk straight ahead","grid":")" +
                           Base64(GridJpeg(Mode::kLevelGround)) + "\"}";
  const auto rest = d_->Rest(Caller::kSiteA, "POST", "/v1/predict", body);
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 409) << rest->body;
  EXPECT_NE(rest->body.find("\"status\":\"ALREADY_EXISTS\""), std::string::npos) << rest->body;

  const auto stm_after = d_->StmSessions();
  EXPECT_EQ(stm_after.size(), stm_before.size()) << "a refused event created an STM session";
  EXPECT_EQ(stm_after.at("site-a-1").entries, 2) << "a refused event was appended to STM";
  EXPECT_DOUBLE_EQ(stm_after.at("site-a-1").newest, stm_before.at("site-a-1").newest);
  const auto held_after = d_->LtmEvent("dup-1");
  ASSERT_TRUE(held_after);
  EXPECT_EQ(held_after->access_count(), held_before->access_count()) << "a refused event reinforced memories";
  EXPECT_EQ(held_after->session_id(), "site-a-1");
  EXPECT_EQ(d_->LtmCounts()["site-a"], 2);

  // The session goes on.
  EXPECT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-1", "site-a", "next-1", 3)).ok());
  EXPECT_EQ(d_->StmSessions().at("site-a-1").entries, 3);
}

TEST_F(Refusals, PendingEventsReadZeroWhenIdle) {
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(d_->Predict(Caller::kSiteA, Deployment::Event("site-a-p", "site-a", "", i)).ok());
  // The worker that answered the last event leaves the queue just after the
  // answer is sent; idle is once it has.
  std::optional<double> pending = d_->Metric("locomem_pending_events");
  for (int i = 0; i < 100 && pending != std::optional<double>(0.0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    pending = d_->Metric("locomem_pending_events");
  }
  EXPECT_EQ(pending, std::optional<double>(0.0));
}

}  // namespace
}  // namespace locomem::testing
