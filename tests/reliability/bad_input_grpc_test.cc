// Bad input over gRPC, table-driven: malformed PredictionService and
// MemoryService requests against the real binaries. Each case must get its
// canonical code and a message that names the problem; afterwards both
// services are up and STM/LTM are exactly as before (see bad_input_cases.h).
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "bad_input_cases.h"

namespace locomem::testing::bad_input {
namespace {

struct GrpcCase {
  std::string name;
  grpc::StatusCode code;
  std::string message;  ///< substring of the error message
  std::function<grpc::Status(Services&)> run;
};

// Sends `request` to Predict.
grpc::Status Predict(Services& s, const v1::PredictRequest& request) {
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::PredictResult result;
  return s.Prediction()->Predict(&ctx, request, &result);
}

// A valid request of the bad-input session, changed by `mutate`.
GrpcCase PredictCase(std::string name, grpc::StatusCode code, std::string message,
                     std::function<void(v1::PredictRequest&)> mutate) {
  return {std::move(name), code, std::move(message), [mutate = std::move(mutate)](Services& s) {
            v1::PredictRequest r = ValidRequest("bad-grpc", 5000.0);
            mutate(r);
            return Predict(s, r);
          }};
}

void UseFrames(v1::PredictRequest& r, std::vector<std::string> frames) {
  r.clear_grid();
  for (auto& f : frames) r.add_frames(std::move(f));
}

// Raw bytes to a method, bypassing the client's serializer.
grpc::Status RawCall(Services& s, const std::string& method, const std::string& bytes) {
  auto channel = grpc::CreateChannel(s.prediction_address(), grpc::InsecureChannelCredentials());
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  grpc::Slice slice(bytes);
  grpc::ByteBuffer request(&slice, 1);
  auto call = stub.PrepareUnaryCall(&ctx, method, request, &cq);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return status;
}

grpc::Status Feedback(Services& s, const v1::FeedbackRequest& request) {
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::FeedbackResponse response;
  return s.Prediction()->SubmitFeedback(&ctx, request, &response);
}

// An LTM event for the seeded namespace with the given embedding sizes.
v1::LtmEvent LtmEventOf(const Services& s, int text_dim, int image_dim) {
  v1::LtmEvent e;
  e.set_namespace_(s.ltm_namespace());
  for (int i = 0; i < text_dim; ++i) e.add_text_embedding(i == 0 ? 1.0f : 0.0f);
  for (int i = 0; i < image_dim; ++i) e.add_image_embedding(i == 1 ? 1.0f : 0.0f);
  e.set_mode(v1::LEVEL_GROUND_NAVIGATION);
  e.mutable_scores()->set_confidence(0.8);
  e.mutable_scores()->set_importance(0.5);
  e.set_command("walk");
  e.set_timestamp(10.0);
  e.set_importance(0.5);
  e.set_last_reinforced(10.0);
  return e;
}

grpc::Status AddLtm(Services& s, const v1::LtmEvent& e) {
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::AddLtmEventRequest req;
  *req.mutable_event() = e;
  v1::AddLtmEventResponse resp;
  return s.Memory()->AddLtmEvent(&ctx, req, &resp);
}

grpc::Status QueryLtm(Services& s, int text_dim, int image_dim) {
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::QueryLtmRequest q;
  q.set_namespace_(s.ltm_namespace());
  for (int i = 0; i < text_dim; ++i) q.add_text_embedding(1.0f);
  for (int i = 0; i < image_dim; ++i) q.add_image_embedding(1.0f);
  q.set_as_of(Services::kSeedNewest);
  v1::QueryLtmResponse resp;
  return s.Memory()->QueryLtm(&ctx, q, &resp);
}

grpc::Status AppendStm(Services& s, const std::string& session, double timestamp) {
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::AppendStmRequest req;
  req.set_session_id(session);
  auto* e = req.mutable_entry();
  e->set_event_id("bad-stm-entry");
  e->set_timestamp(timestamp);
  e->set_mode(v1::LEVEL_GROUND_NAVIGATION);
  e->set_command("walk");
  e->mutable_scores()->set_confidence(0.8);
  v1::AppendStmResponse resp;
  return s.Memory()->AppendStm(&ctx, req, &resp);
}

std::vector<GrpcCase> Cases() {
  using C = grpc::StatusCode;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<GrpcCase> cases = {
      // Images.
      PredictCase("grid_corrupt_jpeg_markers", C::INVALID_ARGUMENT, "JPEG marker structure is corrupt",
                  [](auto& r) { r.set_grid(CorruptJpegMarkers()); }),
      PredictCase("grid_corrupt_jpeg_tables", C::INVALID_ARGUMENT, "grid is not a decodable JPEG/PNG image",
                  [](auto& r) { r.set_grid(CorruptJpegTables()); }),
      PredictCase("grid_truncated_jpeg", C::INVALID_ARGUMENT, "truncated",
                  [](auto& r) { r.set_grid(TruncatedJpeg()); }),
      PredictCase("grid_truncated_png", C::INVALID_ARGUMENT, "grid is not a decodable JPEG/PNG image",
                  [](auto& r) { r.set_grid(TruncatedPng()); }),
      PredictCase("grid_png_bomb_huge_sides", C::INVALID_ARGUMENT, "the largest side allowed is 4096",
                  [](auto& r) { r.set_grid(PngBomb(100000, 100000)); }),
      PredictCase("grid_png_bomb_too_many_pixels", C::INVALID_ARGUMENT, "pixels, more than the limit of",
                  [](auto& r) { r.set_grid(PngBomb(4096, 4096)); }),
      PredictCase("grid_not_an_image", C::INVALID_ARGUMENT, "neither PNG nor JPEG",
                  [](auto& r) { r.set_grid(NotAnImage()); }),
      PredictCase("grid_wrong_size_too_small", C::INVALID_ARGUMENT, "smaller than the minimum frame side",
                  [](auto& r) { r.set_grid(JpegOfSize(60, 60)); }),
      PredictCase("grid_wrong_size_one_strip", C::INVALID_ARGUMENT, "smaller than the minimum frame side",
                  [](auto& r) { r.set_grid(JpegOfSize(900, 40)); }),
      PredictCase("zero_frames_no_grid", C::INVALID_ARGUMENT, "no image", [](auto& r) { r.clear_grid(); }),
      PredictCase("ten_frames", C::INVALID_ARGUMENT, "expected 9 frames, got 10",
                  [](auto& r) {
                    auto frames = ValidFramesPng();
                    frames.push_back(frames.back());
                    UseFrames(r, frames);
                  }),
      PredictCase("eight_frames", C::INVALID_ARGUMENT, "expected 9 frames, got 8",
                  [](auto& r) {
                    auto frames = ValidFramesPng();
                    frames.pop_back();
                    UseFrames(r, frames);
                  }),
      PredictCase("frames_of_unequal_size", C::INVALID_ARGUMENT, "all frames must have the same size",
                  [](auto& r) {
                    auto frames = ValidFramesPng();
                    frames[3] = JpegOfSize(100, 80);
                    UseFrames(r, frames);
                  }),
      PredictCase("frame_5_corrupt", C::INVALID_ARGUMENT, "frame 5 of 9 is not a decodable JPEG/PNG image",
                  [](auto& r) {
                    auto frames = ValidFramesPng();
                    frames[4] = NotAnImage();
                    UseFrames(r, frames);
                  }),
      PredictCase("grid_and_frames", C::INVALID_ARGUMENT, "not both",
                  [](auto& r) {
                    for (auto& f : ValidFramesPng()) r.add_frames(f);
                  }),
      // One image over the per-image limit in a request under the 32 MiB receive limit.
      PredictCase("grid_over_image_limit", C::RESOURCE_EXHAUSTED,
                  "grid is 9437184 bytes, more than the per-image limit of 8388608 bytes",
                  [](auto& r) { r.set_grid(OversizedImage(kImageLimitBytes + (1u << 20))); }),
      PredictCase("frame_3_over_image_limit", C::RESOURCE_EXHAUSTED,
                  "frame 3 of 9 is 8388609 bytes, more than the per-image limit of 8388608 bytes",
                  [](auto& r) {
                    auto frames = ValidFramesPng();
                    frames[2] = OversizedImage(kImageLimitBytes + 1);
                    UseFrames(r, frames);
                  }),
      PredictCase("body_50mb", C::RESOURCE_EXHAUSTED, "larger than max",
                  [](auto& r) { r.set_grid(std::string(50u << 20, '\x7f')); }),
      // Command.
      PredictCase("command_invalid_utf8", C::INVALID_ARGUMENT, "command is not valid UTF-8 (at byte 13)",
                  [](auto& r) { r.set_command(InvalidUtf8Command()); }),
      PredictCase("namespace_invalid_utf8", C::INVALID_ARGUMENT, "namespace is not valid UTF-8 (at byte 0)",
                  [](auto& r) { r.set_namespace_("\xC0\xAF"); }),
      PredictCase("command_100kb", C::INVALID_ARGUMENT, "more than the limit of 2000",
                  [](auto& r) { r.set_command(std::string(100 * 1024, 'a')); }),
      PredictCase("command_empty", C::INVALID_ARGUMENT, "command is empty",
                  [](auto& r) { r.set_command("  \t "); }),
      PredictCase("command_control_character", C::INVALID_ARGUMENT, "control character",
                  [](auto& r) { r.set_command(std::string("walk\x01 forward")); }),
      // Timestamps.
      PredictCase("timestamp_negative", C::INVALID_ARGUMENT, "timestamp is negative",
                  [](auto& r) { r.set_timestamp(-1.5); }),
      PredictCase("timestamp_nan", C::INVALID_ARGUMENT, "timestamp is not a finite number",
                  [nan](auto& r) { r.set_timestamp(nan); }),
      PredictCase("timestamp_infinite", C::INVALID_ARGUMENT, "timestamp is not a finite number",
                  [inf](auto& r) { r.set_timestamp(inf); }),
      PredictCase("timestamp_backwards_in_session", C::FAILED_PRECONDITION, "goes backwards",
                  [](auto& r) {
                    r.set_session_id(Services::kSeedSession);
                    r.set_timestamp(Services::kSeedNewest - 500.0);
                  }),
      // Session and other fields.
      PredictCase("session_id_empty", C::INVALID_ARGUMENT, "session_id is required",
                  [](auto& r) { r.set_session_id(""); }),
      PredictCase("session_id_oversized", C::INVALID_ARGUMENT, "more than 128",
                  [](auto& r) { r.set_session_id(std::string(300, 's')); }),
      PredictCase("session_id_bad_characters", C::INVALID_ARGUMENT, "outside [A-Za-z0-9._:@-]",
                  [](auto& r) { r.set_session_id("worker 7/../etc"); }),
      PredictCase("event_id_oversized", C::INVALID_ARGUMENT, "event_id is 200 bytes",
                  [](auto& r) { r.set_event_id(std::string(200, 'e')); }),
      PredictCase("condition_unknown_enum", C::INVALID_ARGUMENT, "condition: unknown value 42",
                  [](auto& r) { r.set_condition(static_cast<v1::Condition>(42)); }),
      PredictCase("backend_unknown", C::INVALID_ARGUMENT, "is not configured on this server",
                  [](auto& r) { r.set_backend("gpt-17"); }),
      {"stream_bad_event_is_answered_in_stream", C::INVALID_ARGUMENT, "timestamp is negative",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         auto stream = s.Prediction()->StreamPredict(&ctx);
         v1::PredictRequest r = ValidRequest("bad-grpc-stream", 1.0);
         r.set_timestamp(-3.0);
         if (!stream->Write(r)) return grpc::Status(C::UNKNOWN, "stream write failed");
         stream->WritesDone();
         v1::PredictResult result;
         const bool got = stream->Read(&result);
         const grpc::Status end = stream->Finish();
         if (!got) return grpc::Status(C::UNKNOWN, "no result on the stream: " + end.error_message());
         if (!end.ok()) return grpc::Status(C::UNKNOWN, "stream ended with " + end.error_message());
         return grpc::Status(static_cast<C>(result.error().code()), result.error().message());
       }},
      {"stream_invalid_utf8_is_answered_in_stream", C::INVALID_ARGUMENT,
       "command is not valid UTF-8 (at byte 13)",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         auto stream = s.Prediction()->StreamPredict(&ctx);
         v1::PredictRequest bad = ValidRequest("bad-grpc-stream-utf8", 1.0);
         bad.set_command(InvalidUtf8Command());
         if (!stream->Write(bad)) return grpc::Status(C::UNKNOWN, "stream write failed");
         stream->WritesDone();
         v1::PredictResult refused;
         const bool got = stream->Read(&refused);
         const grpc::Status end = stream->Finish();
         if (!got) return grpc::Status(C::UNKNOWN, "no result on the stream: " + end.error_message());
         if (!end.ok()) return grpc::Status(C::UNKNOWN, "stream ended with " + end.error_message());
         return grpc::Status(static_cast<C>(refused.error().code()), refused.error().message());
       }},
      {"not_a_protobuf", C::INVALID_ARGUMENT,
       "the request is not a valid locomem.v1.PredictRequest protobuf message (malformed wire format)",
       [](Services& s) {
         return RawCall(s, "/locomem.v1.PredictionService/Predict",
                        std::string("\xff\xff\xff\xff\xff\x0f", 6));
       }},
      // Session calls.
      {"get_session_unknown", C::NOT_FOUND, "has no short-term memory",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::GetSessionRequest r;
         r.set_session_id("never-seen");
         v1::GetSessionResponse out;
         return s.Prediction()->GetSession(&ctx, r, &out);
       }},
      {"get_session_empty_id", C::INVALID_ARGUMENT, "session_id is required",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::GetSessionResponse out;
         return s.Prediction()->GetSession(&ctx, v1::GetSessionRequest(), &out);
       }},
      {"get_session_invalid_utf8_id", C::INVALID_ARGUMENT, "session_id is not valid UTF-8 (at byte 6)",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::GetSessionRequest r;
         r.set_session_id("worker\xFF");
         v1::GetSessionResponse out;
         return s.Prediction()->GetSession(&ctx, r, &out);
       }},
      // Ending an unknown session is idempotent: OK, existed = false.
      {"end_session_unknown", C::OK, "",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::EndSessionRequest r;
         r.set_session_id("never-seen");
         v1::EndSessionResponse out;
         grpc::Status st = s.Prediction()->EndSession(&ctx, r, &out);
         if (st.ok() && out.existed())
           return grpc::Status(C::UNKNOWN, "existed = true for an unknown session");
         return st;
       }},
      {"end_session_empty_id", C::INVALID_ARGUMENT, "session_id is required",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::EndSessionResponse out;
         return s.Prediction()->EndSession(&ctx, v1::EndSessionRequest(), &out);
       }},
      // Feedback.
      {"feedback_unknown_event", C::NOT_FOUND, "ev-does-not-exist",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_event_id("ev-does-not-exist");
         r.set_confirmed_mode(v1::STAIR_ASCENSION);
         return Feedback(s, r);
       }},
      {"feedback_unknown_mode_enum", C::INVALID_ARGUMENT, "confirmed_mode: unknown value 99",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_event_id(s.seeded_event_ids().front());
         r.set_confirmed_mode(static_cast<v1::LocomotionMode>(99));
         return Feedback(s, r);
       }},
      {"feedback_unknown_mode_name", C::INVALID_ARGUMENT, "'Flying' is not a mode",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_event_id(s.seeded_event_ids().front());
         r.set_confirmed_mode_name("Flying");
         return Feedback(s, r);
       }},
      {"feedback_conflicting_modes", C::INVALID_ARGUMENT, "name different modes",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_event_id(s.seeded_event_ids().front());
         r.set_confirmed_mode(v1::STAIR_ASCENSION);
         r.set_confirmed_mode_name("Level-Ground Navigation");
         return Feedback(s, r);
       }},
      {"feedback_empty_event_id", C::INVALID_ARGUMENT, "event_id is empty",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_confirmed_mode(v1::STAIR_ASCENSION);
         return Feedback(s, r);
       }},
      {"feedback_missing_mode", C::INVALID_ARGUMENT, "confirmed_mode is missing",
       [](Services& s) {
         v1::FeedbackRequest r;
         r.set_event_id(s.seeded_event_ids().front());
         return Feedback(s, r);
       }},
      // Memory service.
      {"memory_add_wrong_text_dimension", C::INVALID_ARGUMENT, "-d image embeddings, got",
       [](Services& s) { return AddLtm(s, LtmEventOf(s, s.text_dimension() + 3, s.image_dimension())); }},
      {"memory_add_wrong_image_dimension", C::INVALID_ARGUMENT, "-d image embeddings, got",
       [](Services& s) { return AddLtm(s, LtmEventOf(s, s.text_dimension(), s.image_dimension() - 1)); }},
      {"memory_query_wrong_dimension", C::INVALID_ARGUMENT, "the query has 7-d",
       [](Services& s) { return QueryLtm(s, 7, s.image_dimension()); }},
      {"memory_add_nan_embedding", C::INVALID_ARGUMENT, "text_embedding",
       [nan](Services& s) {
         v1::LtmEvent e = LtmEventOf(s, s.text_dimension(), s.image_dimension());
         e.set_text_embedding(2, static_cast<float>(nan));
         return AddLtm(s, e);
       }},
      {"memory_add_missing_event", C::INVALID_ARGUMENT, "event is required",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::AddLtmEventResponse resp;
         return s.Memory()->AddLtmEvent(&ctx, v1::AddLtmEventRequest(), &resp);
       }},
      {"memory_batch_with_one_bad_event_adds_none", C::INVALID_ARGUMENT,
       "event 1: scores.confidence must be in [0, 1]",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::AddLtmEventsRequest req;
         *req.add_events() = LtmEventOf(s, s.text_dimension(), s.image_dimension());
         v1::LtmEvent bad = LtmEventOf(s, s.text_dimension(), s.image_dimension());
         bad.mutable_scores()->set_confidence(7.0);
         *req.add_events() = bad;
         v1::AddLtmEventsResponse resp;
         return s.Memory()->AddLtmEvents(&ctx, req, &resp);
       }},
      {"memory_append_stm_backwards", C::FAILED_PRECONDITION, "goes backwards",
       [](Services& s) { return AppendStm(s, Services::kSeedSession, Services::kSeedNewest - 100.0); }},
      {"memory_append_stm_nan_timestamp", C::INVALID_ARGUMENT, "not a finite number",
       [nan](Services& s) { return AppendStm(s, "bad-grpc-memory", nan); }},
      {"memory_append_stm_empty_session", C::INVALID_ARGUMENT, "session_id is empty",
       [](Services& s) { return AppendStm(s, "", 1.0); }},
      {"memory_label_unknown_event", C::NOT_FOUND, "ev-does-not-exist",
       [](Services& s) {
         grpc::ClientContext ctx;
         SetDeadline(ctx);
         v1::LabelLtmEventRequest req;
         req.set_id("ev-does-not-exist");
         req.set_confirmed_mode(v1::LEVEL_GROUND_NAVIGATION);
         v1::LabelLtmEventResponse resp;
         return s.Memory()->LabelLtmEvent(&ctx, req, &resp);
       }},
  };
  return cases;
}

// gtest prints a parameter of a failing test; the name is what matters.
void PrintTo(const GrpcCase& c, std::ostream* os) {
  *os << c.name;
}

using GrpcBadInputTest = BadInputTest<GrpcCase>;

TEST_P(GrpcBadInputTest, IsRejectedWithItsCodeAndChangesNothing) {
  const GrpcCase& c = GetParam();
  Services& s = services();
  ExpectRejectedAndUnchanged(s, c.name, [&] {
    const grpc::Status status = c.run(s);
    EXPECT_EQ(status.error_code(), c.code)
        << c.name << ": got code " << status.error_code() << " (" << status.error_message() << ")";
    EXPECT_NE(status.error_message().find(c.message), std::string::npos)
        << c.name << ": message '" << status.error_message() << "' does not contain '" << c.message << "'";
  });
}

INSTANTIATE_TEST_SUITE_P(Cases, GrpcBadInputTest, ::testing::ValuesIn(Cases()), CaseName());

}  // namespace
}  // namespace locomem::testing::bad_input
