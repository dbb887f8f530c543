#include "http_client.h"

#include <curl/curl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

namespace locomem::agent::http {
namespace {

using Clock = std::chrono::steady_clock;

void EnsureCurlGlobalInit() {
  // curl_global_init is not thread-safe before 7.84 and must run once per
  // process; this is process-wide library initialisation, not owned state.
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

struct CurlDeleter {
  void operator()(CURL* c) const { curl_easy_cleanup(c); }
};
struct SlistDeleter {
  void operator()(curl_slist* l) const { curl_slist_free_all(l); }
};

struct Sink {
  std::string* body;
  std::size_t limit;
  bool overflow = false;
  std::optional<double> retry_after;
};

std::size_t WriteCb(char* data, std::size_t size, std::size_t n, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const std::size_t len = size * n;
  if (sink->body->size() + len > sink->limit) {
    sink->overflow = true;
    return 0;  // aborts the transfer
  }
  sink->body->append(data, len);
  return len;
}

std::size_t HeaderCb(char* data, std::size_t size, std::size_t n, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const std::size_t len = size * n;
  std::string line(data, len);
  const auto colon = line.find(':');
  if (colon != std::string::npos) {
    std::string name = line.substr(0, colon);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name == "retry-after") {
      const std::string value = line.substr(colon + 1);
      char* end = nullptr;
      const double secs = std::strtod(value.c_str(), &end);
      // Only delta-seconds are honoured; an HTTP-date falls back to backoff.
      if (end != value.c_str() && std::isfinite(secs) && secs >= 0) sink->retry_after = secs;
    }
  }
  return len;
}

// 408 (the server gave up waiting for the request), 429 and 5xx are the
// upstream's transient states: worth another attempt, UNAVAILABLE at the end.
bool RetryableHttpStatus(long status) {
  return status == 408 || status == 429 || status >= 500;
}

bool Retryable(const Result<Response>& r, const RetryPolicy& p) {
  if (!r.ok()) {
    return r.status().code() == StatusCode::kUnavailable ||
           (p.retry_on_timeout && r.status().code() == StatusCode::kDeadlineExceeded);
  }
  return RetryableHttpStatus(r->status);
}

}  // namespace

Result<Response> Post(const Request& req) {
  EnsureCurlGlobalInit();
  std::unique_ptr<CURL, CurlDeleter> curl(curl_easy_init());
  if (!curl) return Internal("curl_easy_init failed");
  curl_slist* raw_list = nullptr;
  for (const std::string& h : req.headers) raw_list = curl_slist_append(raw_list, h.c_str());
  std::unique_ptr<curl_slist, SlistDeleter> headers(raw_list);

  Response resp;
  Sink sink{&resp.body, req.max_response_bytes, false, std::nullopt};
  CURL* c = curl.get();
  curl_easy_setopt(c, CURLOPT_URL, req.url.c_str());
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_POST, 1L);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, req.body.data());
  curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(req.body.size()));
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, static_cast<long>(std::max<std::int64_t>(1, req.timeout.count())));
  curl_easy_setopt(
      c, CURLOPT_CONNECTTIMEOUT_MS,
      static_cast<long>(std::max<std::int64_t>(1, std::min(req.connect_timeout, req.timeout).count())));
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, WriteCb);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &sink);
  curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, HeaderCb);
  curl_easy_setopt(c, CURLOPT_HEADERDATA, &sink);
  curl_easy_setopt(c, CURLOPT_ACCEPT_ENCODING, "");
  char errbuf[CURL_ERROR_SIZE] = {0};
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);

  const CURLcode rc = curl_easy_perform(c);
  if (rc != CURLE_OK) {
    const std::string detail = errbuf[0] ? errbuf : curl_easy_strerror(rc);
    if (sink.overflow) {
      return ResourceExhausted("reply from " + req.url + " is larger than " +
                               std::to_string(req.max_response_bytes) + " bytes");
    }
    if (rc == CURLE_OPERATION_TIMEDOUT) {
      return DeadlineExceeded("request to " + req.url + " timed out after " +
                              std::to_string(req.timeout.count()) + " ms (" + detail + ")");
    }
    return Unavailable("request to " + req.url + " failed: " + detail);
  }
  curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &resp.status);
  resp.retry_after_seconds = sink.retry_after;
  return resp;
}

RetryOutcome PostWithRetry(Request req, const RetryPolicy& policy, std::optional<Deadline> deadline) {
  RetryOutcome out;
  std::minstd_rand rng(std::random_device{}());
  const auto base_timeout = req.timeout;
  const int attempts = std::max(1, policy.max_attempts);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline - Clock::now());
      if (left.count() <= 0) {
        if (out.attempts == 0)
          out.last = DeadlineExceeded("deadline expired before the request to " + req.url);
        return out;
      }
      req.timeout = std::min(base_timeout, left);
    }
    out.last = Post(req);
    ++out.attempts;
    if (!Retryable(out.last, policy) || attempt + 1 == attempts) return out;

    // Exponential backoff with jitter (50-100% of the capped step), or the
    // server's Retry-After when it is longer.
    const double cap =
        std::min<double>(static_cast<double>(policy.max_backoff.count()),
                         static_cast<double>(policy.initial_backoff.count()) * std::pow(2.0, attempt));
    std::uniform_real_distribution<double> jitter(0.5, 1.0);
    auto wait = std::chrono::milliseconds(static_cast<std::int64_t>(cap * jitter(rng)));
    if (out.last.ok() && out.last->retry_after_seconds) {
      const auto ra =
          std::chrono::milliseconds(static_cast<std::int64_t>(*out.last->retry_after_seconds * 1000.0));
      if (ra > policy.max_retry_after) return out;
      wait = std::max(wait, ra);
    }
    if (deadline && Clock::now() + wait >= *deadline) return out;
    std::this_thread::sleep_for(wait);
  }
  return out;
}

namespace {

Status HttpErrorStatus(const Response& r, int attempts, const std::string& who) {
  const std::string where = who + " answered HTTP " + std::to_string(r.status);
  const std::string body = Snippet(r.body);
  if (RetryableHttpStatus(r.status)) {
    return Unavailable(where + " after " + std::to_string(attempts) + " attempt(s): " + body);
  }
  if (r.status == 401) return Unauthenticated(where + ": the API key was rejected");
  if (r.status == 403) return PermissionDenied(where + ": access denied");
  if (r.status == 400 || r.status == 422)
    return InvalidArgument(where + ": the request was rejected: " + body);
  return FailedPrecondition(where + " (check base_url and model): " + body);
}

}  // namespace

Status UpstreamStatus(const RetryOutcome& outcome, const Upstream& upstream) {
  if (!outcome.last.ok()) return outcome.last.status().WithContext(upstream.call);
  if (outcome.last->status != 200) return HttpErrorStatus(*outcome.last, outcome.attempts, upstream.server);
  return Status::Ok();
}

Status MalformedReply(const Upstream& upstream, std::string_view what, const std::string& body) {
  return Unavailable(upstream.server + " reply " + std::string(what) + ": " + Snippet(body));
}

std::string JoinUrl(const std::string& base, const std::string& path) {
  std::string b = base;
  while (!b.empty() && b.back() == '/') b.pop_back();
  std::string p = path;
  while (!p.empty() && p.front() == '/') p.erase(p.begin());
  return b + "/" + p;
}

std::string Snippet(const std::string& body) {
  std::string s = body.substr(0, 300);
  for (char& ch : s) {
    if (static_cast<unsigned char>(ch) < 0x20) ch = ' ';
  }
  return body.size() > 300 ? s + "..." : s;
}

}  // namespace locomem::agent::http
