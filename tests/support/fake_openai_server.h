// A local fake OpenAI-compatible HTTP server for tests (real HTTP on a
// loopback port, cpp-httplib). It records every request and answers from a
// script: a FIFO of replies per path, then a default. It stands in for the
// external LLM only; everything else in tests is real.
//
// Paths served: POST /v1/chat/completions, POST /v1/embeddings and POST
// /v1/audio/transcriptions (multipart; any other path is recorded and
// answered with the default too).
// Thread safety: all methods may be called while requests are in flight.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace httplib {
class Server;
}

namespace locomem::testing {

inline constexpr const char* kChatPath = "/v1/chat/completions";
inline constexpr const char* kEmbeddingsPath = "/v1/embeddings";
inline constexpr const char* kTranscriptionsPath = "/v1/audio/transcriptions";

struct FakeReply {
  int status = 200;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  /// Sleep before answering. Longer than the client's timeout = a hang; the
  /// sleep ends early when the server stops.
  std::chrono::milliseconds delay{0};
  /// When set: declares the full body's Content-Length but sends only its
  /// first `truncate_at` bytes, then drops the connection (a truncated reply).
  std::optional<std::size_t> truncate_at;
};

struct RecordedPart {
  std::string name;
  std::string filename;
  std::string content;
};

struct RecordedRequest {
  std::string method;
  std::string path;
  std::string body;                 ///< empty for a multipart body (see parts)
  std::vector<RecordedPart> parts;  ///< multipart/form-data parts, in order
  std::multimap<std::string, std::string> headers;
  /// Body parsed as JSON (discarded value when it is not JSON).
  [[nodiscard]] nlohmann::json json() const;
  [[nodiscard]] std::string header(const std::string& name) const;
};

class FakeOpenAiServer {
 public:
  /// Starts listening on 127.0.0.1 at a free port; aborts the test binary
  /// (FAIL via std::abort) only if no port can be bound at all.
  FakeOpenAiServer();
  ~FakeOpenAiServer();
  FakeOpenAiServer(const FakeOpenAiServer&) = delete;
  FakeOpenAiServer& operator=(const FakeOpenAiServer&) = delete;

  [[nodiscard]] int port() const { return port_; }
  /// "http://127.0.0.1:<port>/v1" (what a client puts in base_url).
  [[nodiscard]] std::string base_url() const;

  /// Appends a scripted reply for `path`.
  void Enqueue(FakeReply reply, const std::string& path = kChatPath);
  /// Reply used when the path's script is empty (default: HTTP 500 "script exhausted").
  void SetDefault(FakeReply reply, const std::string& path = kChatPath);
  /// When set, called first for every request; a value overrides the script.
  void SetResponder(std::function<std::optional<FakeReply>(const RecordedRequest&)> responder);
  /// Answer /v1/embeddings without a script: a deterministic unit vector of
  /// `dim` floats derived from the input text (0 disables).
  void ServeEmbeddings(int dim);

  [[nodiscard]] std::vector<RecordedRequest> requests() const;
  [[nodiscard]] std::size_t request_count() const;
  /// Polls until at least `n` requests were recorded or `timeout` passes.
  bool WaitForRequests(std::size_t n, std::chrono::milliseconds timeout) const;

  // --- Reply builders ---
  /// A chat completion whose message content is `content`.
  static FakeReply Chat(const std::string& content, int prompt_tokens = 120, int completion_tokens = 80);
  /// Chat(perception.dump()).
  static FakeReply ChatJson(const nlohmann::json& perception, int prompt_tokens = 120,
                            int completion_tokens = 80);
  static FakeReply Error(int status, const std::string& message,
                         std::optional<double> retry_after_seconds = {});
  static FakeReply Embeddings(const std::vector<std::vector<float>>& vectors);
  /// A verbose_json transcription of `text` with one segment of the given
  /// scores (OpenAI's and whisper.cpp's shape); no segment when avg_logprob is unset.
  static FakeReply Transcription(const std::string& text, std::optional<double> avg_logprob = -0.1,
                                 double no_speech_prob = 0.02);
  /// A valid perception record in the wire format with the given mode/scores.
  static nlohmann::json Perception(const std::string& mode = "Level-Ground Navigation",
                                   double confidence = 0.9, double vagueness = 0.1, double discrepancy = 0.1,
                                   double importance = 0.5);

 private:
  FakeReply Answer(const RecordedRequest& req);
  bool SleepUnlessStopped(std::chrono::milliseconds d);

  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  bool stopping_ = false;
  std::map<std::string, std::deque<FakeReply>> script_;
  std::map<std::string, FakeReply> defaults_;
  std::function<std::optional<FakeReply>(const RecordedRequest&)> responder_;
  int embeddings_dim_ = 0;
  std::vector<RecordedRequest> requests_;
};

/// A loopback port with nothing listening (connection refused).
int ClosedLoopbackPort();

}  // namespace locomem::testing
