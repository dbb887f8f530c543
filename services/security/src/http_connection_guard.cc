// The REST connection guard (see http_connection_guard.h).
// httplib 0.11 lets a subclass replace the per-connection function
// (process_and_close_socket, virtual) and call the request parser
// (process_request, protected) with any httplib::Stream; everything else
// (routing, handlers, responses) stays httplib's.
#include "locomem/security/http_connection_guard.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/ssl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "locomem/transport/http_status.h"
#include "tls_internal.h"

namespace locomem::security {
namespace {

using Clock = std::chrono::steady_clock;

constexpr ssize_t kTimedOut = -2;
// Over its cap, a connection is served only if it is a health probe that
// says so within this time.
constexpr auto kProbeWindow = std::chrono::seconds(1);

int MsUntil(Clock::time_point until) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(left, 0, 1 << 30));
}

/// Waits for `events` on `fd` until `until`: 1 ready, 0 timed out, -1 error.
int WaitFd(int fd, short events, Clock::time_point until) {
  while (true) {
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, MsUntil(until));
    if (r > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0 ? 1 : 0;
    if (r == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

/// The peer's (or, with `local`, this end's) address and port of a socket.
std::string SocketAddress(int fd, bool local, int* port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  *port = -1;
  auto* sa = reinterpret_cast<sockaddr*>(&addr);
  if ((local ? ::getsockname(fd, sa, &len) : ::getpeername(fd, sa, &len)) != 0) return "";
  char buf[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, buf, sizeof buf);
    *port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, buf, sizeof buf);
    *port = ntohs(a->sin6_port);
  }
  return buf;
}

/// A canned error response (written on the raw socket, httplib never sees
/// it) with the status and body of the one mapping.
std::string CannedResponse(const Status& status, const char* reason_phrase, bool retry_after) {
  const transport::HttpError e = transport::ToHttpError(status);
  return "HTTP/1.1 " + std::to_string(e.status) + " " + reason_phrase +
         "\r\nContent-Type: application/json\r\nConnection: close\r\n" + transport::kStatusHeader + ": " +
         e.code_name + "\r\n" + (retry_after ? "Retry-After: 1\r\n" : "") +
         "Content-Length: " + std::to_string(e.body.size()) + "\r\n\r\n" + e.body;
}

/// State shared by every connection of one server: limits, the per-address counts.
class GuardState {
 public:
  GuardState(HttpConnectionLimits limits, std::function<void(HttpShedReason)> on_shed)
      : limits_(limits), on_shed_(std::move(on_shed)) {}
  const HttpConnectionLimits& limits() const { return limits_; }
  void Shed(HttpShedReason reason) const {
    if (on_shed_) on_shed_(reason);
  }
  /// Counts a connection of `address`; true when it is within the cap.
  bool Open(const std::string& address) {
    std::lock_guard lock(mu_);
    const std::size_t n = ++open_[address];
    return limits_.max_connections_per_client == 0 || n <= limits_.max_connections_per_client;
  }
  void Close(const std::string& address) {
    std::lock_guard lock(mu_);
    const auto it = open_.find(address);
    if (it != open_.end() && --it->second == 0) open_.erase(it);
  }

 private:
  const HttpConnectionLimits limits_;
  const std::function<void(HttpShedReason)> on_shed_;
  std::mutex mu_;
  std::unordered_map<std::string, std::size_t> open_;
};

/// The connection as httplib's parser reads it, with the guard's deadlines.
/// The socket is non-blocking; every wait is a poll() bounded by the
/// nearest deadline. A shed stream has written its own answer (408/503):
/// later reads fail and httplib's writes are dropped.
class GuardedStream final : public httplib::Stream {
 public:
  GuardedStream(int fd, SSL* ssl, const GuardState& state) : fd_(fd), ssl_(ssl), state_(state) {}

  /// A new request starts: its request line and headers are due within the header timeout.
  void BeginRequest() {
    phase_ = Phase::kHeaders;
    header_deadline_ = Clock::now() + state_.limits().header_timeout;
    window_ = 0;
  }
  /// True when the next request's first byte arrived within `timeout`.
  bool WaitForRequest(std::chrono::milliseconds timeout) {
    if (Buffered() > 0) return true;
    const auto until = Clock::now() + timeout;
    const ssize_t n = Fill(until);
    return n > 0;
  }
  /// Reads until at least `n` bytes are buffered or `until` passes; the buffered bytes.
  std::string_view Peek(std::size_t n, Clock::time_point until) {
    while (Buffered() < n && Fill(until) > 0) {
    }
    return {buf_.data() + pos_, Buffered()};
  }
  /// Answers with a canned error and closes the stream for httplib.
  void Refuse(HttpShedReason reason, const std::string& response) {
    if (shed_) return;
    shed_ = true;
    state_.Shed(reason);
    WriteAll(response.data(), response.size());
  }
  [[nodiscard]] bool shed() const { return shed_; }
  /// True once a response announced "Connection: close".
  [[nodiscard]] bool close_after_response() const { return close_after_response_; }

  bool is_readable() const override { return Buffered() > 0 || (ssl_ != nullptr && SSL_pending(ssl_) > 0); }
  bool is_writable() const override {
    return !shed_ && WaitFd(fd_, POLLOUT, Clock::now() + state_.limits().io_timeout) == 1;
  }

  ssize_t read(char* ptr, size_t size) override {
    if (shed_) return -1;
    if (Buffered() == 0) {
      auto until = Clock::now() + state_.limits().io_timeout;
      HttpShedReason reason = HttpShedReason::kIoTimeout;
      if (phase_ == Phase::kHeaders && header_deadline_ < until) {
        until = header_deadline_;
        reason = HttpShedReason::kHeaderTimeout;
      } else if (phase_ == Phase::kBody && state_.limits().min_body_bytes_per_second > 0) {
        // The body must average the minimum rate once the grace (the header
        // timeout) has passed: the next byte is due by then.
        const double due_s =
            std::max(std::chrono::duration<double>(state_.limits().header_timeout).count(),
                     static_cast<double>(body_bytes_ + 1) / state_.limits().min_body_bytes_per_second);
        const auto due =
            body_start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due_s));
        if (due < until) {
          until = due;
          reason = HttpShedReason::kSlowBody;
        }
      }
      const ssize_t n = until <= Clock::now() ? kTimedOut : Fill(until);
      if (n == kTimedOut) {
        Refuse(reason, TimeoutResponse(reason));
        return -1;
      }
      if (n <= 0) return n;
    }
    const std::size_t take = std::min(size, Buffered());
    std::memcpy(ptr, buf_.data() + pos_, take);
    pos_ += take;
    Track(ptr, take);
    return static_cast<ssize_t>(take);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (shed_) return -1;
    // httplib keeps a connection whose handler answered "Connection: close"; the guard ends it.
    const std::string_view data(ptr, size);
    if (data.starts_with("HTTP/1.") && data.find("\r\nConnection: close\r\n") != std::string_view::npos)
      close_after_response_ = true;
    return WriteAll(ptr, size) ? static_cast<ssize_t>(size) : -1;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = SocketAddress(fd_, false, &port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = SocketAddress(fd_, true, &port);
  }
  socket_t socket() const override { return fd_; }

 private:
  enum class Phase { kHeaders, kBody };

  std::size_t Buffered() const { return len_ - pos_; }

  // Reads once into the buffer, waiting until `until`: bytes read, 0 at EOF,
  // -1 on error, kTimedOut.
  ssize_t Fill(Clock::time_point until) {
    if (pos_ == len_) pos_ = len_ = 0;
    if (len_ == buf_.size()) {  // compact (only Peek can get here)
      std::memmove(buf_.data(), buf_.data() + pos_, len_ - pos_);
      len_ -= pos_;
      pos_ = 0;
      if (len_ == buf_.size()) return -1;
    }
    while (true) {
      short wait_for = POLLIN;
      ssize_t n = 0;
      if (ssl_ != nullptr) {
        const int r = SSL_read(ssl_, buf_.data() + len_, static_cast<int>(buf_.size() - len_));
        if (r > 0) {
          n = r;
        } else {
          const int err = SSL_get_error(ssl_, r);
          if (err == SSL_ERROR_ZERO_RETURN) return 0;
          if (err == SSL_ERROR_WANT_WRITE) {
            wait_for = POLLOUT;
          } else if (err != SSL_ERROR_WANT_READ) {
            return -1;
          }
          n = -1;
        }
      } else {
        n = ::recv(fd_, buf_.data() + len_, buf_.size() - len_, 0);
        if (n == 0) return 0;
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
      }
      if (n > 0) {
        len_ += static_cast<std::size_t>(n);
        return n;
      }
      const int w = WaitFd(fd_, wait_for, until);
      if (w == 0) return kTimedOut;
      if (w < 0) return -1;
    }
  }

  bool WriteAll(const char* ptr, std::size_t size) {
    std::size_t done = 0;
    while (done < size) {
      short wait_for = POLLOUT;
      ssize_t n = 0;
      if (ssl_ != nullptr) {
        const int r =
            SSL_write(ssl_, ptr + done, static_cast<int>(std::min<std::size_t>(size - done, 1 << 20)));
        if (r > 0) {
          n = r;
        } else {
          const int err = SSL_get_error(ssl_, r);
          if (err == SSL_ERROR_WANT_READ) {
            wait_for = POLLIN;
          } else if (err != SSL_ERROR_WANT_WRITE) {
            return false;
          }
        }
      } else {
        n = ::send(fd_, ptr + done, size - done, MSG_NOSIGNAL);
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return false;
      }
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (WaitFd(fd_, wait_for, Clock::now() + state_.limits().io_timeout) != 1) return false;
    }
    return true;
  }

  // Watches the bytes httplib takes during the headers for their end (an
  // empty line), where the body's rate clock starts.
  void Track(const char* ptr, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (phase_ == Phase::kBody) {
        body_bytes_ += n - i;
        return;
      }
      window_ = (window_ << 8) | static_cast<unsigned char>(ptr[i]);
      if ((window_ & 0xffffffffu) == 0x0d0a0d0au || (window_ & 0xffffu) == 0x0a0au) {
        phase_ = Phase::kBody;
        body_start_ = Clock::now();
        body_bytes_ = 0;
      }
    }
  }

  std::string TimeoutResponse(HttpShedReason reason) const {
    const auto& l = state_.limits();
    std::string message;
    switch (reason) {
      case HttpShedReason::kHeaderTimeout:
        message = "request line and headers not received within " + std::to_string(l.header_timeout.count()) +
                  " ms (server.http_header_timeout_ms)";
        break;
      case HttpShedReason::kSlowBody:
        message = "request body arrives slower than " +
                  std::to_string(static_cast<long long>(l.min_body_bytes_per_second)) +
                  " bytes/s (server.http_min_body_bytes_per_second)";
        break;
      default:
        message = "no data for " + std::to_string(l.io_timeout.count()) + " ms (server.http_io_timeout_ms)";
        break;
    }
    return CannedResponse(RequestTimeout(message), "Request Timeout", false);
  }

  const int fd_;
  SSL* const ssl_;
  const GuardState& state_;
  std::array<char, 16384> buf_{};
  std::size_t pos_ = 0, len_ = 0;
  Phase phase_ = Phase::kHeaders;
  Clock::time_point header_deadline_{};
  Clock::time_point body_start_{};
  std::size_t body_bytes_ = 0;
  std::uint64_t window_ = 0;
  bool shed_ = false;
  bool close_after_response_ = false;
};

bool IsHealthProbe(std::string_view head) {
  for (std::string_view route : {"GET /healthz", "GET /readyz"}) {
    if (head.size() > route.size() && head.substr(0, route.size()) == route &&
        (head[route.size()] == ' ' || head[route.size()] == '?'))
      return true;
  }
  return false;
}

/// A pool that starts `min` threads and adds one whenever a connection would
/// otherwise wait, up to `max`.
class ElasticPool final : public httplib::TaskQueue {
 public:
  ElasticPool(std::size_t min, std::size_t max) : max_(std::max<std::size_t>(1, max)) {
    std::lock_guard lock(mu_);
    for (std::size_t i = 0; i < std::min(min, max_); ++i) threads_.emplace_back([this] { Work(); });
  }
  ~ElasticPool() override = default;

  void enqueue(std::function<void()> fn) override {
    std::lock_guard lock(mu_);
    jobs_.push_back(std::move(fn));
    if (jobs_.size() > idle_ && threads_.size() < max_) {
      threads_.emplace_back([this] { Work(); });
    } else {
      cv_.notify_one();
    }
  }

  void shutdown() override {
    std::vector<std::thread> threads;
    {
      std::lock_guard lock(mu_);
      stop_ = true;
      threads.swap(threads_);
    }
    cv_.notify_all();
    for (auto& t : threads) t.join();
  }

 private:
  void Work() {
    std::unique_lock lock(mu_);
    while (true) {
      ++idle_;
      cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      --idle_;
      if (jobs_.empty()) return;  // stopping and nothing left
      auto fn = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      fn();
      lock.lock();
    }
  }

  const std::size_t max_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  std::size_t idle_ = 0;
  bool stop_ = false;
};

/// What the factory's servers offer besides httplib's interface.
class ListenerTuning {
 public:
  virtual ~ListenerTuning() = default;
  /// Re-listens on the bound socket with a longer accept queue.
  virtual bool WidenBacklog(int backlog) = 0;
};

/// httplib::Server or SSLServer whose connections go through the guard.
template <class Base>
class GuardedServer final : public Base, public ListenerTuning {
 public:
  bool WidenBacklog(int backlog) override {
    const socket_t sock = this->svr_sock_;
    return sock != INVALID_SOCKET && ::listen(sock, backlog) == 0;
  }

  template <class... Args>
  explicit GuardedServer(std::shared_ptr<GuardState> state, Args&&... args)
      : Base(std::forward<Args>(args)...), state_(std::move(state)) {
    const HttpConnectionLimits& l = state_->limits();
    this->new_task_queue = [l] { return new ElasticPool(l.threads, l.max_connections); };
    // httplib's default sets SO_REUSEPORT, which lets a second process bind
    // the same port and take a share of its connections.
    this->set_socket_options([reuse_port = l.reuse_port](socket_t sock) {
      const int one = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (reuse_port) ::setsockopt(sock, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one);
    });
  }

 private:
  bool process_and_close_socket(socket_t sock) override {
    const int flags = ::fcntl(sock, F_GETFL, 0);
    ::fcntl(sock, F_SETFL, flags | O_NONBLOCK);
    // No Nagle: a kept request's response waited for the delayed ACK (~40 ms).
    const int one = 1;
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    int port = 0;
    const std::string address = SocketAddress(sock, false, &port);
    const bool within_cap = state_->Open(address);
    SSL* ssl = nullptr;
    bool ok = false;
    if constexpr (std::is_same_v<Base, httplib::SSLServer>) ssl = Handshake(sock);
    bool refused_with_body = false;
    if (std::is_same_v<Base, httplib::Server> || ssl != nullptr)
      ok = Serve(sock, ssl, within_cap, &refused_with_body);
    if (ssl != nullptr) {
      SSL_shutdown(ssl);
      SSL_free(ssl);
    }
    state_->Close(address);
    LingeringClose(sock, refused_with_body);
    return ok;
  }

  // A close with unread bytes resets the connection and can destroy a refusal
  // sent before the body: end our side, drop what arrives (bounded) first.
  static void LingeringClose(socket_t sock, bool body_may_follow) {
    char probe = 0;
    if (body_may_follow || ::recv(sock, &probe, 1, MSG_PEEK | MSG_DONTWAIT) > 0) {
      ::shutdown(sock, SHUT_WR);
      constexpr auto kLinger = std::chrono::seconds(2);
      constexpr std::size_t kMaxDrained = 64u << 20;
      const auto until = Clock::now() + kLinger;
      std::array<char, 16384> sink{};
      std::size_t drained = 0;
      while (drained < kMaxDrained && WaitFd(sock, POLLIN, until) == 1) {
        const ssize_t n = ::recv(sock, sink.data(), sink.size(), 0);
        if (n <= 0 && !(n < 0 && (errno == EAGAIN || errno == EINTR))) break;
        if (n > 0) drained += static_cast<std::size_t>(n);
      }
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }

  // TLS handshake within the header timeout; null when it failed or was too slow.
  SSL* Handshake(socket_t sock) {
    if constexpr (std::is_same_v<Base, httplib::SSLServer>) {
      SSL* ssl = SSL_new(this->ssl_context());
      if (ssl == nullptr) return nullptr;
      SSL_set_fd(ssl, sock);
      const auto until = Clock::now() + state_->limits().header_timeout;
      while (true) {
        const int r = SSL_accept(ssl);
        if (r == 1) return ssl;
        const int err = SSL_get_error(ssl, r);
        short wait_for = 0;
        if (err == SSL_ERROR_WANT_READ) wait_for = POLLIN;
        if (err == SSL_ERROR_WANT_WRITE) wait_for = POLLOUT;
        if (wait_for == 0 || WaitFd(sock, wait_for, until) != 1) {
          if (wait_for != 0) state_->Shed(HttpShedReason::kHeaderTimeout);
          SSL_free(ssl);
          return nullptr;
        }
      }
    } else {
      (void)sock;
      return nullptr;
    }
  }

  bool Serve(socket_t sock, SSL* ssl, bool within_cap, bool* closed_by_response) {
    GuardedStream strm(sock, ssl, *state_);
    strm.BeginRequest();
    std::size_t count = this->keep_alive_max_count_;
    if (!within_cap) {
      // Over the cap: only a health probe, one request.
      if (!IsHealthProbe(strm.Peek(13, Clock::now() + kProbeWindow))) {
        strm.Refuse(HttpShedReason::kTooManyConnections,
                    CannedResponse(Unavailable("too many connections from this address (at most " +
                                               std::to_string(state_->limits().max_connections_per_client) +
                                               ", server.http_max_connections_per_client); retry later"),
                                   "Service Unavailable", true));
        return false;
      }
      count = 1;
    }
    const auto setup = [ssl](httplib::Request& req) {
      if (ssl != nullptr) req.ssl = ssl;
    };
    bool ok = false;
    bool first = true;
    while (this->is_running() && count > 0) {
      if (!first) {
        if (!strm.WaitForRequest(state_->limits().keep_alive_timeout)) break;
        strm.BeginRequest();
      }
      first = false;
      bool connection_closed = false;
      ok = this->process_request(strm, count == 1, connection_closed, setup);
      *closed_by_response = strm.close_after_response();
      if (!ok || connection_closed || strm.shed() || *closed_by_response) break;
      --count;
    }
    return ok;
  }

  std::shared_ptr<GuardState> state_;
};

}  // namespace

std::string_view HttpShedReasonName(HttpShedReason reason) {
  switch (reason) {
    case HttpShedReason::kHeaderTimeout:
      return "header_timeout";
    case HttpShedReason::kSlowBody:
      return "slow_body";
    case HttpShedReason::kIoTimeout:
      return "io_timeout";
    case HttpShedReason::kTooManyConnections:
      return "too_many_connections";
  }
  return "unknown";
}

Status ValidateHttpConnectionLimits(const HttpConnectionLimits& l) {
  if (l.threads < 1 || l.threads > 4096) return InvalidArgument("server.http_threads: must be in [1, 4096]");
  if (l.max_connections < l.threads || l.max_connections > 65536)
    return InvalidArgument("server.http_max_connections: must be in [http_threads, 65536]");
  if (l.header_timeout.count() < 1) return InvalidArgument("server.http_header_timeout_ms: must be > 0");
  if (l.io_timeout.count() < 1) return InvalidArgument("server.http_io_timeout_ms: must be > 0");
  if (l.keep_alive_timeout.count() < 1)
    return InvalidArgument("server.http_keep_alive_timeout_ms: must be > 0");
  if (!(l.min_body_bytes_per_second >= 0))
    return InvalidArgument("server.http_min_body_bytes_per_second: must be >= 0");
  return Status::Ok();
}

Status WidenListenBacklog(httplib::Server& server, int backlog) {
  auto* tuning = dynamic_cast<ListenerTuning*>(&server);
  if (tuning == nullptr) return InvalidArgument("not a server made by MakeGuardedHttpServer");
  if (!tuning->WidenBacklog(backlog)) return Unavailable("cannot re-listen with a longer accept queue");
  return Status::Ok();
}

Result<std::unique_ptr<httplib::Server>> MakeGuardedHttpServer(const TlsServerConfig& tls,
                                                               const HttpConnectionLimits& limits,
                                                               std::function<void(HttpShedReason)> on_shed) {
  LOCOMEM_RETURN_IF_ERROR(ValidateTlsServerConfig(tls));
  LOCOMEM_RETURN_IF_ERROR(ValidateHttpConnectionLimits(limits));
  auto state = std::make_shared<GuardState>(limits, std::move(on_shed));
  if (!tls.enabled()) return std::unique_ptr<httplib::Server>(new GuardedServer<httplib::Server>(state));
  internal::IgnoreSigpipeUnlessHandled();
  auto server = std::make_unique<GuardedServer<httplib::SSLServer>>(
      state, [tls](SSL_CTX& ctx) { return internal::SetupHttpSslContext(ctx, tls); });
  if (!server->is_valid()) return InvalidArgument("tls: cannot set up the HTTPS server");
  return std::unique_ptr<httplib::Server>(std::move(server));
}

}  // namespace locomem::security
