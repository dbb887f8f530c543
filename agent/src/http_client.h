// libcurl behind one RAII wrapper, with bounded retries (private header).
//
// Every request has an explicit timeout; retries use exponential backoff with
// jitter, honour Retry-After, and never run past the caller's deadline.
// Thread safety: the functions are reentrant (one curl easy handle per call).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "locomem/status.h"

namespace locomem::agent::http {

using Deadline = std::chrono::steady_clock::time_point;

struct Request {
  std::string url;
  std::vector<std::string> headers;  ///< "Name: value"
  std::string body;                  ///< POSTed as-is
  std::chrono::milliseconds timeout{30000};
  std::chrono::milliseconds connect_timeout{5000};
  std::size_t max_response_bytes = 8u << 20;
};

struct Response {
  long status = 0;
  std::string body;
  std::optional<double> retry_after_seconds;  ///< from a Retry-After header (delta-seconds)
};

/// One POST. Transport failures: DEADLINE_EXCEEDED (timed out), UNAVAILABLE
/// (cannot connect/resolve, connection reset, ...), RESOURCE_EXHAUSTED (reply
/// larger than max_response_bytes). Any HTTP status is a successful Response.
Result<Response> Post(const Request& req);

struct RetryPolicy {
  int max_attempts = 4;  ///< total attempts, >= 1
  std::chrono::milliseconds initial_backoff{500};
  std::chrono::milliseconds max_backoff{8000};
  /// A Retry-After longer than this is not waited for (the error is returned).
  std::chrono::milliseconds max_retry_after{30000};
  bool retry_on_timeout = false;  ///< a timed-out attempt already used its budget
};

/// Outcome of PostWithRetry: the last response, or the last transport error.
struct RetryOutcome {
  Result<Response> last = Unavailable("no attempt made");
  int attempts = 0;
};

/// Retries 429, 5xx and UNAVAILABLE transport errors. Each attempt's timeout
/// is min(req.timeout, time left to `deadline`). Stops early when the next
/// wait would pass the deadline.
RetryOutcome PostWithRetry(Request req, const RetryPolicy& policy, std::optional<Deadline> deadline);

/// The final error of an OpenAI-compatible call that got HTTP `r.status`
/// (not 200) after `attempts`: UNAVAILABLE (429/5xx), UNAUTHENTICATED (401),
/// PERMISSION_DENIED (403), INVALID_ARGUMENT (400/422: the request was
/// rejected), FAILED_PRECONDITION (404 and other 4xx: check base_url and
/// model). `who` names the server in the message ("LLM server").
Status MapHttpError(const Response& r, int attempts, const std::string& who);

/// "https://host/v1/" + "chat/completions" without doubled slashes.
std::string JoinUrl(const std::string& base, const std::string& path);

/// First 300 bytes of a body, for error messages (never the request).
std::string Snippet(const std::string& body);

}  // namespace locomem::agent::http
