#include "raw_h2.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::uint8_t kData = 0x0, kHeaders = 0x1, kRstStream = 0x3, kSettings = 0x4, kPing = 0x6,
                       kGoaway = 0x7, kWindowUpdate = 0x8;
constexpr std::uint8_t kEndStream = 0x1, kAck = 0x1, kEndHeaders = 0x4, kPadded = 0x8;

void Put32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xff));
}

std::uint32_t Get32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

// HPACK integer with a 7-bit prefix (string lengths, no Huffman).
void PutLength(std::string& out, std::size_t n) {
  if (n < 127) {
    out.push_back(static_cast<char>(n));
    return;
  }
  out.push_back(static_cast<char>(127));
  n -= 127;
  while (n >= 128) {
    out.push_back(static_cast<char>((n & 0x7f) | 0x80));
    n >>= 7;
  }
  out.push_back(static_cast<char>(n));
}

// A literal header field without indexing, with a literal name.
void PutHeader(std::string& out, const std::string& name, const std::string& value) {
  out.push_back(0);
  PutLength(out, name.size());
  out += name;
  PutLength(out, value.size());
  out += value;
}

int MsUntil(Clock::time_point until) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
  return static_cast<int>(std::max<long long>(0, left));
}

}  // namespace

std::unique_ptr<RawH2Connection> RawH2Connection::Open(int port, std::uint32_t initial_window) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) return nullptr;
  // Frames go out as written (Nagle would hold each small frame for the server's delayed ACK).
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  std::unique_ptr<RawH2Connection> c(new RawH2Connection(fd));
  if (!SendAll(fd, "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n")) return nullptr;
  std::string settings;
  settings.push_back(0);
  settings.push_back(0x4);  // SETTINGS_INITIAL_WINDOW_SIZE
  Put32(settings, initial_window);
  if (!c->SendFrame(kSettings, 0, 0, settings)) return nullptr;
  return c;
}

RawH2Connection::~RawH2Connection() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawH2Connection::SendFrame(std::uint8_t type, std::uint8_t flags, std::uint32_t stream,
                                const std::string& payload) {
  if (fd_ < 0) return false;
  std::string frame;
  const auto n = static_cast<std::uint32_t>(payload.size());
  frame.push_back(static_cast<char>((n >> 16) & 0xff));
  frame.push_back(static_cast<char>((n >> 8) & 0xff));
  frame.push_back(static_cast<char>(n & 0xff));
  frame.push_back(static_cast<char>(type));
  frame.push_back(static_cast<char>(flags));
  Put32(frame, stream & 0x7fffffffu);
  frame += payload;
  return SendAll(fd_, frame);
}

std::uint32_t RawH2Connection::StartCall(const std::string& path, const std::string& token,
                                         const std::string& extra_name, const std::string& extra_value) {
  std::string block;
  PutHeader(block, ":method", "POST");
  PutHeader(block, ":scheme", "http");
  PutHeader(block, ":path", path);
  PutHeader(block, ":authority", "localhost");
  PutHeader(block, "content-type", "application/grpc");
  PutHeader(block, "te", "trailers");
  if (!token.empty()) PutHeader(block, "authorization", "Bearer " + token);
  if (!extra_name.empty()) PutHeader(block, extra_name, extra_value);
  const std::uint32_t id = next_stream_;
  next_stream_ += 2;
  if (!SendFrame(kHeaders, kEndHeaders, id, block)) return 0;
  send_windows_[id] = initial_stream_window_;
  streams_[id];
  return id;
}

bool RawH2Connection::SendMessage(std::uint32_t stream, const std::string& message, bool end_stream,
                                  std::chrono::milliseconds timeout) {
  std::string framed;
  framed.push_back(0);  // not compressed
  Put32(framed, static_cast<std::uint32_t>(message.size()));
  framed += message;
  const auto until = Clock::now() + timeout;
  std::size_t sent = 0;
  while (sent < framed.size()) {
    const std::int64_t window = std::min(conn_window_, send_windows_[stream]);
    if (window <= 0) {
      // A stream the server has ended or reset will never get more window.
      if (const auto it = streams_.find(stream);
          it != streams_.end() && (it->second.ended || it->second.reset))
        return false;
      if (Clock::now() >= until || fd_ < 0) return false;
      ReadFrame(std::min(until, Clock::now() + std::chrono::milliseconds(100)));
      continue;
    }
    const std::size_t n = std::min<std::size_t>(
        {framed.size() - sent, static_cast<std::size_t>(window), static_cast<std::size_t>(max_frame_)});
    const bool last = sent + n == framed.size();
    if (!SendFrame(kData, last && end_stream ? kEndStream : 0, stream, framed.substr(sent, n))) return false;
    sent += n;
    conn_window_ -= static_cast<std::int64_t>(n);
    send_windows_[stream] -= static_cast<std::int64_t>(n);
  }
  return true;
}

bool RawH2Connection::ReadFrame(Clock::time_point until) {
  while (fd_ >= 0) {
    if (in_.size() >= 9) {
      const std::size_t len = (static_cast<unsigned char>(in_[0]) << 16) |
                              (static_cast<unsigned char>(in_[1]) << 8) | static_cast<unsigned char>(in_[2]);
      if (in_.size() >= 9 + len) {
        const auto type = static_cast<std::uint8_t>(in_[3]);
        const auto flags = static_cast<std::uint8_t>(in_[4]);
        const std::uint32_t stream = Get32(in_, 5) & 0x7fffffffu;
        const std::string payload = in_.substr(9, len);
        in_.erase(0, 9 + len);
        Handle(type, flags, stream, payload);
        return true;
      }
    }
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, MsUntil(until)) <= 0) return false;
    char buf[65536];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) {
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    in_.append(buf, static_cast<std::size_t>(n));
  }
  return false;
}

void RawH2Connection::Handle(std::uint8_t type, std::uint8_t flags, std::uint32_t stream,
                             const std::string& payload) {
  switch (type) {
    case kSettings:
      if ((flags & kAck) != 0) return;
      for (std::size_t at = 0; at + 6 <= payload.size(); at += 6) {
        const int id =
            (static_cast<unsigned char>(payload[at]) << 8) | static_cast<unsigned char>(payload[at + 1]);
        const std::uint32_t value = Get32(payload, at + 2);
        if (id == 0x4) {
          const std::int64_t delta = static_cast<std::int64_t>(value) - initial_stream_window_;
          for (auto& [id_, w] : send_windows_) w += delta;
          initial_stream_window_ = value;
        } else if (id == 0x5) {
          max_frame_ = value;
        } else if (id == 0x3) {
          max_concurrent_streams_ = value;
        }
      }
      SendFrame(kSettings, kAck, 0, "");
      return;
    case kPing:
      if ((flags & kAck) == 0) SendFrame(kPing, kAck, 0, payload);
      return;
    case kWindowUpdate: {
      const std::int64_t inc = Get32(payload, 0) & 0x7fffffffu;
      if (stream == 0) {
        conn_window_ += inc;
      } else {
        send_windows_[stream] += inc;
      }
      return;
    }
    case kGoaway:
      goaway_ = true;
      return;
    case kRstStream:
      streams_[stream].reset = true;
      streams_[stream].reset_code = payload.size() >= 4 ? Get32(payload, 0) : 0;
      return;
    case kHeaders:
      if ((flags & kEndStream) != 0) streams_[stream].ended = true;
      return;
    case kData: {
      std::size_t n = payload.size();
      if ((flags & kPadded) != 0 && n > 0) n -= 1 + static_cast<unsigned char>(payload[0]);
      streams_[stream].data_bytes += n;
      if ((flags & kEndStream) != 0) streams_[stream].ended = true;
      return;
    }
    default:
      return;
  }
}

void RawH2Connection::Pump(std::chrono::milliseconds duration) {
  const auto until = Clock::now() + duration;
  while (fd_ >= 0 && Clock::now() < until) ReadFrame(until);
}

bool RawH2Connection::WaitClosed(std::uint32_t stream, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (true) {
    const StreamState s = this->stream(stream);
    if (s.ended || s.reset) return true;
    if (fd_ < 0 || Clock::now() >= until) return false;
    ReadFrame(until);
  }
}

RawH2Connection::StreamState RawH2Connection::stream(std::uint32_t id) const {
  const auto it = streams_.find(id);
  return it == streams_.end() ? StreamState{} : it->second;
}

}  // namespace locomem::testing
