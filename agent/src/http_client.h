// libcurl behind one RAII wrapper, with bounded retries (private header).
//
// Every request has an explicit timeout; retries use exponential backoff with
// jitter, honour Retry-After, and never run past the caller's deadline.
// Thread safety: the functions are reentrant (one curl easy handle per call).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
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

/// Names of an OpenAI-compatible upstream in error messages.
struct Upstream {
  std::string call;    ///< context of a transport failure, e.g. "LLM call"
  std::string server;  ///< who answered an HTTP error, e.g. "LLM server"
};

/// The one mapping of an OpenAI-compatible call's outcome to a Status, used by
/// the LLM backend, the remote embedder and the transcriber alike:
///   HTTP 200                 OK (the caller parses the reply; MalformedReply if it cannot)
///   transport failure        its own code, prefixed with `call`: DEADLINE_EXCEEDED
///                            (timed out), UNAVAILABLE (refused, reset, unresolvable),
///                            RESOURCE_EXHAUSTED (reply over the size limit)
///   HTTP 429, 5xx            UNAVAILABLE (after the retries)
///   HTTP 401                 UNAUTHENTICATED (the API key was rejected)
///   HTTP 403                 PERMISSION_DENIED
///   HTTP 400, 422            INVALID_ARGUMENT (the request was rejected)
///   HTTP 404, other 4xx      FAILED_PRECONDITION (check base_url and model)
Status UpstreamStatus(const RetryOutcome& outcome, const Upstream& upstream);

/// UNAVAILABLE: a 200 reply that is not what the API promises (not JSON, a
/// field missing): "<server> reply <what>: <snippet of body>".
Status MalformedReply(const Upstream& upstream, std::string_view what, const std::string& body);

/// "https://host/v1/" + "chat/completions" without doubled slashes.
std::string JoinUrl(const std::string& base, const std::string& path);

/// First 300 bytes of a body, for error messages (never the request).
std::string Snippet(const std::string& body);

}  // namespace locomem::agent::http
