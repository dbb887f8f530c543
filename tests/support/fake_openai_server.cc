#include "support/fake_openai_server.h"

#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace locomem::testing {

nlohmann::json RecordedRequest::json() const {
  return nlohmann::json::parse(body, nullptr, false);
}

std::string RecordedRequest::header(const std::string& name) const {
  for (const auto& [k, v] : headers) {
    if (k.size() == name.size() && std::equal(k.begin(), k.end(), name.begin(), [](char a, char b) {
          return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
        })) {
      return v;
    }
  }
  return {};
}

FakeOpenAiServer::FakeOpenAiServer() : server_(std::make_unique<httplib::Server>()) {
  server_->set_payload_max_length(64u << 20);
  server_->set_read_timeout(30, 0);
  server_->set_write_timeout(30, 0);
  auto handler = [this](const httplib::Request& req, httplib::Response& res) {
    RecordedRequest rec;
    rec.method = req.method;
    rec.path = req.path;
    rec.body = req.body;
    for (const auto& [k, v] : req.headers) rec.headers.emplace(k, v);
    // httplib splits multipart bodies (transcriptions) into files.
    for (const auto& [name, file] : req.files) rec.parts.push_back({name, file.filename, file.content});
    {
      std::lock_guard lock(mu_);
      requests_.push_back(rec);
    }
    cv_.notify_all();
    const FakeReply reply = Answer(rec);
    if (reply.delay.count() > 0 && !SleepUnlessStopped(reply.delay)) {
      res.status = 503;
      return;
    }
    res.status = reply.status;
    for (const auto& [k, v] : reply.headers) res.set_header(k, v);
    if (reply.truncate_at && *reply.truncate_at < reply.body.size()) {
      // Full length declared, part sent, then the provider fails: httplib
      // closes the connection mid-body.
      const std::string part = reply.body.substr(0, *reply.truncate_at);
      res.set_content_provider(reply.body.size(), "application/json",
                               [part](std::size_t offset, std::size_t, httplib::DataSink& sink) {
                                 if (offset < part.size()) sink.write(part.data() + offset, part.size() - offset);
                                 return offset < part.size();
                               });
      return;
    }
    res.set_content(reply.body, "application/json");
  };
  server_->Post(R"(/.*)", handler);
  server_->Get(R"(/.*)", handler);
  port_ = server_->bind_to_any_port("127.0.0.1");
  if (port_ <= 0) {
    std::fprintf(stderr, "FakeOpenAiServer: cannot bind a loopback port\n");
    std::abort();
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  for (int i = 0; i < 2000 && !server_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

FakeOpenAiServer::~FakeOpenAiServer() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string FakeOpenAiServer::base_url() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/v1";
}

void FakeOpenAiServer::Enqueue(FakeReply reply, const std::string& path) {
  std::lock_guard lock(mu_);
  script_[path].push_back(std::move(reply));
}

void FakeOpenAiServer::SetDefault(FakeReply reply, const std::string& path) {
  std::lock_guard lock(mu_);
  defaults_[path] = std::move(reply);
}

void FakeOpenAiServer::SetResponder(
    std::function<std::optional<FakeReply>(const RecordedRequest&)> responder) {
  std::lock_guard lock(mu_);
  responder_ = std::move(responder);
}

void FakeOpenAiServer::ServeEmbeddings(int dim) {
  std::lock_guard lock(mu_);
  embeddings_dim_ = dim;
}

std::vector<RecordedRequest> FakeOpenAiServer::requests() const {
  std::lock_guard lock(mu_);
  return requests_;
}

std::size_t FakeOpenAiServer::request_count() const {
  std::lock_guard lock(mu_);
  return requests_.size();
}

bool FakeOpenAiServer::WaitForRequests(std::size_t n, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout, [&] { return requests_.size() >= n; });
}

bool FakeOpenAiServer::SleepUnlessStopped(std::chrono::milliseconds d) {
  std::unique_lock lock(mu_);
  return !cv_.wait_for(lock, d, [&] { return stopping_; });
}

FakeReply FakeOpenAiServer::Answer(const RecordedRequest& req) {
  std::function<std::optional<FakeReply>(const RecordedRequest&)> responder;
  {
    std::lock_guard lock(mu_);
    responder = responder_;
  }
  if (responder) {
    if (auto r = responder(req)) return *r;
  }
  std::lock_guard lock(mu_);
  auto& q = script_[req.path];
  if (!q.empty()) {
    FakeReply r = std::move(q.front());
    q.pop_front();
    return r;
  }
  if (req.path == kEmbeddingsPath && embeddings_dim_ > 0) {
    // Deterministic vector from the input text (FNV-1a driven LCG).
    const auto j = req.json();
    std::string input =
        (j.is_object() && j.contains("input") && j["input"].is_string()) ? j["input"].get<std::string>() : "";
    std::uint64_t h = 1469598103934665603ull;
    for (char c : input) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    std::vector<float> v(static_cast<std::size_t>(embeddings_dim_));
    double norm = 0;
    for (float& x : v) {
      h = h * 6364136223846793005ull + 1442695040888963407ull;
      x = static_cast<float>(static_cast<double>(h >> 11) / 9007199254740992.0 - 0.5);
      norm += static_cast<double>(x) * x;
    }
    for (float& x : v) x = static_cast<float>(x / std::sqrt(norm));
    return Embeddings({v});
  }
  if (const auto it = defaults_.find(req.path); it != defaults_.end()) return it->second;
  return Error(500, "fake server: script exhausted for " + req.path);
}

FakeReply FakeOpenAiServer::Chat(const std::string& content, int prompt_tokens, int completion_tokens) {
  nlohmann::json body = {
      {"id", "chatcmpl-fake"},
      {"object", "chat.completion"},
      {"created", 0},
      {"model", "fake-model"},
      {"choices", nlohmann::json::array({{{"index", 0},
                                          {"message", {{"role", "assistant"}, {"content", content}}},
                                          {"finish_reason", "stop"}}})},
      {"usage",
       {{"prompt_tokens", prompt_tokens},
        {"completion_tokens", completion_tokens},
        {"total_tokens", prompt_tokens + completion_tokens}}}};
  return FakeReply{200, body.dump(), {}, {}, {}};
}

FakeReply FakeOpenAiServer::ChatJson(const nlohmann::json& perception, int prompt_tokens,
                                     int completion_tokens) {
  return Chat(perception.dump(), prompt_tokens, completion_tokens);
}

FakeReply FakeOpenAiServer::Error(int status, const std::string& message,
                                  std::optional<double> retry_after_seconds) {
  FakeReply r;
  r.status = status;
  r.body = nlohmann::json{{"error", {{"message", message}, {"type", "fake_error"}}}}.dump();
  if (retry_after_seconds) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", *retry_after_seconds);
    r.headers.emplace_back("Retry-After", buf);
  }
  return r;
}

FakeReply FakeOpenAiServer::Embeddings(const std::vector<std::vector<float>>& vectors) {
  nlohmann::json data = nlohmann::json::array();
  for (std::size_t i = 0; i < vectors.size(); ++i) {
    data.push_back({{"object", "embedding"}, {"index", i}, {"embedding", vectors[i]}});
  }
  nlohmann::json body = {{"object", "list"},
                         {"data", data},
                         {"model", "fake-embedding"},
                         {"usage", {{"prompt_tokens", 5}, {"total_tokens", 5}}}};
  return FakeReply{200, body.dump(), {}, {}, {}};
}

FakeReply FakeOpenAiServer::Transcription(const std::string& text, std::optional<double> avg_logprob,
                                          double no_speech_prob) {
  nlohmann::json body = {{"text", text}, {"language", "english"}};
  if (avg_logprob) {
    body["task"] = "transcribe";
    body["segments"] = nlohmann::json::array(
        {{{"id", 0}, {"text", text}, {"avg_logprob", *avg_logprob}, {"no_speech_prob", no_speech_prob}}});
  }
  return FakeReply{200, body.dump(), {}, {}, {}};
}

nlohmann::json FakeOpenAiServer::Perception(const std::string& mode, double confidence, double vagueness,
                                            double discrepancy, double importance) {
  return {{"chain_of_thought",
           "1. Frame analysis: ... 2. Command interpretation: ... 3. Discrepancy: ... 4. Transition "
           "safety: ..."},
          {"locomotion_mode", mode},
          {"confidence", confidence},
          {"vagueness", vagueness},
          {"discrepancy", discrepancy},
          {"importance", importance},
          {"environment", "construction"},
          {"primary_object", "ladder"},
          {"secondary_objects", nlohmann::json::array({"scaffold", "bucket"})},
          {"spatial_relationship", "in front of the worker"},
          {"short_summary", "The worker says they are walking; the frames show a corridor."}};
}

int ClosedLoopbackPort() {
  // Bind to port 0, read the port, close: nothing listens there afterwards
  // (another process could grab it, which loopback tests accept as unlikely).
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

}  // namespace locomem::testing
