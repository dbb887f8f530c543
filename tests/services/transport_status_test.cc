// locomem_transport_status: Status <-> grpc::Status and the one Status ->
// (HTTP status, JSON body) table, with a reason for every HTTP status that a
// locomem REST listener sends.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "locomem/transport/grpc_status.h"
#include "locomem/transport/http_status.h"

namespace locomem::transport {
namespace {

using nlohmann::json;

TEST(TransportStatusTest, GrpcRoundTripKeepsCodeAndMessage) {
  for (int c = 0; c <= 16; ++c) {
    const Status s(static_cast<StatusCode>(c), "msg");
    const grpc::Status g = ToGrpcStatus(s);
    EXPECT_EQ(static_cast<int>(g.error_code()), c);
    const Status back = FromGrpcStatus(g);
    EXPECT_EQ(back.code(), s.code());
    if (c != 0) {
      EXPECT_EQ(back.message(), "msg");
    }
  }
  // A non-canonical code from a peer is UNKNOWN, with its message.
  const Status odd = FromGrpcStatus(grpc::Status(static_cast<grpc::StatusCode>(42), "odd"));
  EXPECT_EQ(odd.code(), StatusCode::kUnknown);
  EXPECT_EQ(odd.message(), "odd");
}

TEST(TransportStatusTest, HttpTableByCode) {
  EXPECT_EQ(HttpStatusFor(InvalidArgument("x")), 400);
  EXPECT_EQ(HttpStatusFor(FailedPrecondition("x")), 400);
  EXPECT_EQ(HttpStatusFor(NotFound("x")), 404);
  EXPECT_EQ(HttpStatusFor(ResourceExhausted("x")), 429);
  EXPECT_EQ(HttpStatusFor(Unavailable("x")), 503);
  EXPECT_EQ(HttpStatusFor(DeadlineExceeded("x")), 504);
  EXPECT_EQ(HttpStatusFor(Internal("x")), 500);
  EXPECT_EQ(ErrorJson(InvalidArgument("bad \"x\"")),
            R"({"error":{"code":400,"message":"bad \"x\"","status":"INVALID_ARGUMENT"}})");
}

// A payload over a size limit is RESOURCE_EXHAUSTED on gRPC but 413 on REST
// (the client must send less; 429 would tell it to retry the same request).
TEST(TransportStatusTest, PayloadTooLargeIsResourceExhaustedOverGrpcAnd413OverHttp) {
  const Status too_large =
      PayloadTooLarge("grid is 9437184 bytes, more than the per-image limit of 8388608 bytes");
  EXPECT_EQ(too_large.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(too_large.reason(), StatusReason::kPayloadTooLarge);
  EXPECT_EQ(ToGrpcStatus(too_large).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(ToGrpcStatus(too_large).error_message(), too_large.message());
  EXPECT_EQ(HttpStatusFor(too_large), 413);
  EXPECT_NE(ErrorJson(too_large).find(R"("code":413)"), std::string::npos) << ErrorJson(too_large);
  EXPECT_NE(ErrorJson(too_large).find(R"("status":"RESOURCE_EXHAUSTED")"), std::string::npos);
  // Context keeps the reason; a plain RESOURCE_EXHAUSTED (rate/queue limit) stays 429.
  EXPECT_EQ(HttpStatusFor(too_large.WithContext("request")), 413);
  EXPECT_EQ(HttpStatusFor(ResourceExhausted("too many events queued")), 429);
  EXPECT_EQ(HttpStatusFor(InvalidArgument("x")), 400);
}

struct Sent {
  int http;                 // an HTTP status a locomem REST listener sends
  Status status;            // the Status it is built from
  const char* code_name;    // the body's "status" (and X-Locomem-Status)
  const char* reason_name;  // the body's "reason", "" when the code alone gives the status
};

// Every HTTP error status the prediction gateway, its security guard and its
// connection guard send (docs/API.md's error table). Each has a Status, and
// its response is made by ToHttpError alone.
std::vector<Sent> EverySentStatus() {
  return {
      {400, InvalidArgument("grid: invalid base64"), "INVALID_ARGUMENT", ""},
      {400, FailedPrecondition("the session was ended"), "FAILED_PRECONDITION", ""},
      {400, Status(StatusCode::kOutOfRange, "offset"), "OUT_OF_RANGE", ""},
      {401, Unauthenticated("missing bearer token"), "UNAUTHENTICATED", ""},
      {403, PermissionDenied("role 'viewer' may not call this route"), "PERMISSION_DENIED", ""},
      {404, NotFound("no such route"), "NOT_FOUND", ""},
      {408, RequestTimeout("request line and headers not received within 10000 ms"), "DEADLINE_EXCEEDED",
       "REQUEST_TIMEOUT"},
      {409, Status(StatusCode::kAlreadyExists, "event exists"), "ALREADY_EXISTS", ""},
      {409, Aborted("conflict"), "ABORTED", ""},
      {413, PayloadTooLarge("request body larger than the configured limit"), "RESOURCE_EXHAUSTED",
       "PAYLOAD_TOO_LARGE"},
      {414, Status(StatusCode::kInvalidArgument, "HTTP error 414", StatusReason::kUriTooLong),
       "INVALID_ARGUMENT", "URI_TOO_LONG"},
      {415, UnsupportedMediaType("unsupported Content-Type 'text/plain': send application/json"),
       "INVALID_ARGUMENT", "UNSUPPORTED_MEDIA_TYPE"},
      {416, Status(StatusCode::kInvalidArgument, "HTTP error 416", StatusReason::kRangeNotSatisfiable),
       "INVALID_ARGUMENT", "RANGE_NOT_SATISFIABLE"},
      {429, ResourceExhausted("rate limit exceeded"), "RESOURCE_EXHAUSTED", ""},
      {499, Cancelled("the client went away"), "CANCELLED", ""},
      {500, Internal("internal error"), "INTERNAL", ""},
      {500, Status(StatusCode::kUnknown, "?"), "UNKNOWN", ""},
      {500, DataLoss("checksum mismatch"), "DATA_LOSS", ""},
      {501, Status(StatusCode::kUnimplemented, "no such method"), "UNIMPLEMENTED", ""},
      {503, Unavailable("too many connections from this address"), "UNAVAILABLE", ""},
      {503, Overloaded("the event would start past its decision budget"), "RESOURCE_EXHAUSTED", "OVERLOADED"},
      {504, DeadlineExceeded("the prediction took longer than its deadline"), "DEADLINE_EXCEEDED", ""},
  };
}

TEST(TransportStatusTest, EverySentHttpStatusHasAStatusAndTheOneBody) {
  std::set<int> covered;
  for (const Sent& c : EverySentStatus()) {
    SCOPED_TRACE(c.http);
    const HttpError e = ToHttpError(c.status);
    EXPECT_EQ(e.status, c.http);
    EXPECT_EQ(e.status, HttpStatusFor(c.status));
    EXPECT_EQ(e.code_name, c.code_name);
    EXPECT_EQ(e.body, ErrorJson(c.status));
    const json b = json::parse(e.body, nullptr, false);
    ASSERT_TRUE(b.is_object()) << e.body;
    ASSERT_EQ(b.size(), 1u) << e.body;
    const json& err = b["error"];
    EXPECT_EQ(err["code"], c.http);
    EXPECT_EQ(err["status"], c.code_name);
    EXPECT_EQ(err["message"], c.status.message());
    if (*c.reason_name == '\0') {
      EXPECT_EQ(err.size(), 3u) << e.body;
    } else {
      EXPECT_EQ(err["reason"], c.reason_name);
      EXPECT_EQ(err.size(), 4u) << e.body;
    }
    covered.insert(c.http);
  }
  EXPECT_EQ(covered,
            (std::set<int>{400, 401, 403, 404, 408, 409, 413, 414, 415, 416, 429, 499, 500, 501, 503, 504}));
}

TEST(TransportStatusTest, UnsupportedMediaTypeIs415WithItsReasonAndInvalidArgumentOverGrpc) {
  const Status s = UnsupportedMediaType("unsupported Content-Type 'text/plain': send application/json");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(HttpStatusFor(s), 415);
  EXPECT_EQ(
      ErrorJson(s),
      R"({"error":{"code":415,"message":"unsupported Content-Type 'text/plain': send application/json",)"
      R"("reason":"UNSUPPORTED_MEDIA_TYPE","status":"INVALID_ARGUMENT"}})");
  EXPECT_EQ(ToGrpcStatus(s).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // The reason survives WithContext.
  EXPECT_EQ(HttpStatusFor(s.WithContext("body")), 415);
}

TEST(TransportStatusTest, AReasonRefinesOnlyItsOwnCode) {
  // A reason under another code does not change that code's HTTP status.
  const Status odd(StatusCode::kInternal, "x", StatusReason::kUnsupportedMediaType);
  EXPECT_EQ(HttpStatusFor(odd), 500);
  EXPECT_EQ(HttpStatusFor(RequestTimeout("slow client")), 408);
  EXPECT_EQ(HttpStatusFor(DeadlineExceeded("slow server")), 504);
}

TEST(TransportStatusTest, InvalidUtf8InAMessageDoesNotBreakTheBody) {
  const std::string body = ErrorJson(InvalidArgument("field '\xff\xfe' is unknown"));
  EXPECT_TRUE(json::parse(body, nullptr, false).is_object()) << body;
}

}  // namespace
}  // namespace locomem::transport
