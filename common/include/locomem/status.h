// The one error model of locomem's core libraries.
//
// Every fallible function in common/, memory_store/ and agent/ returns a
// Status or a Result<T>; exceptions never cross a library boundary. The codes
// are gRPC's canonical codes so that services map them 1:1 (see
// locomem/transport/grpc_status.h and http_status.h in services/transport_status).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace locomem {

enum class StatusCode : int {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
  kUnauthenticated = 16,
};

/// Canonical upper-case name, e.g. "INVALID_ARGUMENT".
std::string_view StatusCodeName(StatusCode code);

/// A finer cause under a canonical code, for transports that tell more causes
/// apart than the codes do. gRPC sends only the code; REST answers each reason
/// with its own HTTP status (locomem/transport/http_status.h) and names it in
/// the error body's "reason":
///   RESOURCE_EXHAUSTED + kPayloadTooLarge     413 (the client must send less;
///                                              plain RESOURCE_EXHAUSTED is 429: retry later)
///   INVALID_ARGUMENT   + kUnsupportedMediaType 415 (send another Content-Type)
///   INVALID_ARGUMENT   + kUriTooLong           414 (the request line is over the limit)
///   INVALID_ARGUMENT   + kRangeNotSatisfiable  416 (a Range header the reply cannot meet)
///   DEADLINE_EXCEEDED  + kRequestTimeout       408 (the client sent too slowly;
///                                              plain DEADLINE_EXCEEDED is 504: the server was slow)
///   RESOURCE_EXHAUSTED + kOverloaded           503 (the server shed the request because it could
///                                              not answer in time; 429 says the caller sent too much)
enum class StatusReason : int {
  kNone = 0,
  kPayloadTooLarge = 1,       ///< a request or a part of it (one image) is over a size limit
  kUnsupportedMediaType = 2,  ///< the body's Content-Type is not one the route accepts
  kUriTooLong = 3,            ///< the request line is longer than the server reads
  kRangeNotSatisfiable = 4,   ///< the Range header asks for bytes the reply does not have
  kRequestTimeout = 5,        ///< the client did not send its request (headers, body) in time
  kOverloaded = 6,            ///< shed: the server could not start the request within its budget
};

/// Upper-case name of a reason, e.g. "PAYLOAD_TOO_LARGE"; "" for kNone.
std::string_view StatusReasonName(StatusReason reason);

/// A code, a human-readable message that says what is wrong, and an optional reason.
class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message, StatusReason reason = StatusReason::kNone)
      : code_(code), message_(std::move(message)), reason_(reason) {}

  static Status Ok() { return {}; }

  [[nodiscard]] bool ok() const { return code_ == StatusCode::kOk; }
  [[nodiscard]] StatusCode code() const { return code_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] StatusReason reason() const { return reason_; }
  /// "INVALID_ARGUMENT: command is empty".
  [[nodiscard]] std::string ToString() const;

  /// Returns a copy whose message is prefixed with `context + ": "` (same code and reason).
  [[nodiscard]] Status WithContext(std::string_view context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  StatusReason reason_ = StatusReason::kNone;
};

inline Status InvalidArgument(std::string msg) {
  return {StatusCode::kInvalidArgument, std::move(msg)};
}
inline Status NotFound(std::string msg) {
  return {StatusCode::kNotFound, std::move(msg)};
}
inline Status FailedPrecondition(std::string msg) {
  return {StatusCode::kFailedPrecondition, std::move(msg)};
}
inline Status Unavailable(std::string msg) {
  return {StatusCode::kUnavailable, std::move(msg)};
}
inline Status Internal(std::string msg) {
  return {StatusCode::kInternal, std::move(msg)};
}
inline Status DeadlineExceeded(std::string msg) {
  return {StatusCode::kDeadlineExceeded, std::move(msg)};
}
inline Status ResourceExhausted(std::string msg) {
  return {StatusCode::kResourceExhausted, std::move(msg)};
}
/// RESOURCE_EXHAUSTED because the request (or one of its parts) is over a size
/// limit; the message should name the limit. REST answers it with 413.
inline Status PayloadTooLarge(std::string msg) {
  return {StatusCode::kResourceExhausted, std::move(msg), StatusReason::kPayloadTooLarge};
}
/// Shed because the server could not start the request in time (REST 503 + Retry-After).
inline Status Overloaded(std::string msg) {
  return {StatusCode::kResourceExhausted, std::move(msg), StatusReason::kOverloaded};
}
/// INVALID_ARGUMENT because the body's Content-Type is not accepted; the message
/// should name the accepted types. REST answers it with 415.
inline Status UnsupportedMediaType(std::string msg) {
  return {StatusCode::kInvalidArgument, std::move(msg), StatusReason::kUnsupportedMediaType};
}
/// DEADLINE_EXCEEDED because the client did not send its request in time (not
/// the server being slow); the message should name the limit. REST answers it with 408.
inline Status RequestTimeout(std::string msg) {
  return {StatusCode::kDeadlineExceeded, std::move(msg), StatusReason::kRequestTimeout};
}
inline Status DataLoss(std::string msg) {
  return {StatusCode::kDataLoss, std::move(msg)};
}
inline Status PermissionDenied(std::string msg) {
  return {StatusCode::kPermissionDenied, std::move(msg)};
}
inline Status Unauthenticated(std::string msg) {
  return {StatusCode::kUnauthenticated, std::move(msg)};
}
inline Status Cancelled(std::string msg) {
  return {StatusCode::kCancelled, std::move(msg)};
}
inline Status Aborted(std::string msg) {
  return {StatusCode::kAborted, std::move(msg)};
}

/// A value or the Status that explains why there is none.
template <typename T>
class Result {
 public:
  Result(T value) : data_(std::move(value)) {}        // NOLINT(google-explicit-constructor)
  Result(Status status) : data_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (std::get<Status>(data_).ok()) data_ = Status(StatusCode::kInternal, "Result built from an OK status");
  }

  [[nodiscard]] bool ok() const { return std::holds_alternative<T>(data_); }
  /// The error; Status::Ok() when a value is held.
  [[nodiscard]] Status status() const { return ok() ? Status::Ok() : std::get<Status>(data_); }

  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace locomem

#define LOCOMEM_CONCAT_INNER(a, b) a##b
#define LOCOMEM_CONCAT(a, b) LOCOMEM_CONCAT_INNER(a, b)

/// Returns the Status from the enclosing function when `expr` is not OK.
#define LOCOMEM_RETURN_IF_ERROR(expr)                  \
  do {                                                 \
    ::locomem::Status locomem_status_ = (expr);        \
    if (!locomem_status_.ok()) return locomem_status_; \
  } while (false)

#define LOCOMEM_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()

/// `LOCOMEM_ASSIGN_OR_RETURN(auto x, F());` assigns the value or returns the error.
#define LOCOMEM_ASSIGN_OR_RETURN(lhs, expr) \
  LOCOMEM_ASSIGN_OR_RETURN_IMPL(LOCOMEM_CONCAT(locomem_result_, __LINE__), lhs, expr)
