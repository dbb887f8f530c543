// A raw HTTP/2 client for attacks that gRPC's own client cannot make: a
// connection whose streams never grant the server any window (the server can
// send headers but no message), and calls that send HEADERS and nothing else.
//
// It speaks just enough HTTP/2 for gRPC over cleartext: the preface, its own
// SETTINGS, HEADERS as HPACK literals without indexing, DATA within the
// server's flow-control windows, SETTINGS and PING acknowledgements. It never
// sends WINDOW_UPDATE, and it does not decode the server's header blocks: per
// stream it records whether the server ended it (END_STREAM on HEADERS or
// DATA) or reset it (RST_STREAM), and whether DATA arrived.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace locomem::testing {

class RawH2Connection {
 public:
  struct StreamState {
    bool ended = false;  ///< END_STREAM seen (trailers)
    bool reset = false;  ///< RST_STREAM seen
    std::uint32_t reset_code = 0;
    std::size_t data_bytes = 0;  ///< DATA payload received
  };

  /// Connects to 127.0.0.1:`port` and sends the preface with
  /// SETTINGS_INITIAL_WINDOW_SIZE = `initial_window` (0: the server may send
  /// no DATA on any stream). nullptr when the connection fails.
  static std::unique_ptr<RawH2Connection> Open(int port, std::uint32_t initial_window);
  ~RawH2Connection();
  RawH2Connection(const RawH2Connection&) = delete;
  RawH2Connection& operator=(const RawH2Connection&) = delete;

  /// Opens a gRPC call on `path` (e.g. "/locomem.v1.PredictionService/Predict")
  /// with a bearer token unless empty, and extra header `extra_name: extra_value`
  /// when set; the stream stays open. Returns its id (0 on failure).
  std::uint32_t StartCall(const std::string& path, const std::string& token,
                          const std::string& extra_name = "", const std::string& extra_value = "");
  /// Sends one gRPC message (length-prefixed) on `stream`, waiting for the
  /// server's windows as needed (at most `timeout`). False on failure.
  bool SendMessage(std::uint32_t stream, const std::string& message, bool end_stream,
                   std::chrono::milliseconds timeout = std::chrono::seconds(30));
  /// Reads and handles frames for `duration` (or until the peer closes).
  void Pump(std::chrono::milliseconds duration);
  /// Pumps until `stream` was ended or reset, or `timeout` passed; true if it was.
  bool WaitClosed(std::uint32_t stream, std::chrono::milliseconds timeout);

  [[nodiscard]] StreamState stream(std::uint32_t id) const;
  [[nodiscard]] bool goaway() const { return goaway_; }
  /// The server's SETTINGS_MAX_CONCURRENT_STREAMS; nullopt until it sent one.
  [[nodiscard]] std::optional<std::uint32_t> max_concurrent_streams() const {
    return max_concurrent_streams_;
  }
  [[nodiscard]] bool closed() const { return fd_ < 0; }

 private:
  explicit RawH2Connection(int fd) : fd_(fd) {}
  bool SendFrame(std::uint8_t type, std::uint8_t flags, std::uint32_t stream, const std::string& payload);
  // Reads one frame if one arrives before `until`; false on timeout or close.
  bool ReadFrame(std::chrono::steady_clock::time_point until);
  void Handle(std::uint8_t type, std::uint8_t flags, std::uint32_t stream, const std::string& payload);

  int fd_ = -1;
  std::string in_;
  std::uint32_t next_stream_ = 1;
  std::int64_t conn_window_ = 65535;
  std::int64_t initial_stream_window_ = 65535;
  std::uint32_t max_frame_ = 16384;
  std::map<std::uint32_t, std::int64_t> send_windows_;
  std::map<std::uint32_t, StreamState> streams_;
  bool goaway_ = false;
  std::optional<std::uint32_t> max_concurrent_streams_;
};

}  // namespace locomem::testing
