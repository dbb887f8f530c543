// REST driver: POST /v1/predict with the JSON body of the REST gateway
// ({session_id, event_id, command, timestamp, grid: base64}) over
// `connections` keep-alive HTTP connections, one worker thread each
// (cpp-httplib clients are blocking). A session always uses the same
// connection so that its events stay in order.
#include <httplib.h>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>

#include "locomem/loadgen/driver.h"

namespace locomem::loadgen {
namespace {

std::string Base64(const std::string& in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const auto n = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                   static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const auto n =
        (static_cast<unsigned char>(in[i]) << 16) | (two ? static_cast<unsigned char>(in[i + 1]) << 8 : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += two ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

Outcome OutcomeOfResponse(const httplib::Result& res) {
  Outcome o;
  if (!res) {
    o.error = "TRANSPORT";
    o.message = httplib::to_string(res.error());
    return o;
  }
  const nlohmann::json body = nlohmann::json::parse(res->body, nullptr, /*allow_exceptions=*/false);
  if (res->status == 200) {
    o.ok = true;
    if (body.is_object()) {
      o.degraded = body.value("degraded", false);
      o.refined = body.value("refined", false);
    }
    return o;
  }
  o.error = "HTTP_" + std::to_string(res->status);
  if (body.is_object() && body.contains("error") && body["error"].is_object()) {
    const auto& e = body["error"];
    if (e.contains("status") && e["status"].is_string()) o.error = e["status"].get<std::string>();
    if (e.contains("message") && e["message"].is_string()) o.message = e["message"].get<std::string>();
  }
  if (o.message.empty()) o.message = "HTTP " + std::to_string(res->status) + ": " + res->body.substr(0, 200);
  return o;
}

class RestDriver final : public Driver {
 public:
  explicit RestDriver(const DriverOptions& options) : options_(options) {
    const int n = std::max(1, options.connections);
    for (int i = 0; i < n; ++i) {
      workers_.push_back(std::make_unique<Worker>());
      Worker* w = workers_.back().get();
      w->thread = std::thread([this, w] { Loop(*w); });
    }
  }
  ~RestDriver() override { Shutdown(); }

  std::string_view name() const override { return "rest"; }

  Status Connect(std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto client = MakeClient();
    while (true) {
      // Any HTTP answer (even 404) proves the server accepts connections.
      if (client->Get("/healthz")) return Status::Ok();
      if (std::chrono::steady_clock::now() >= deadline) {
        return Unavailable("cannot connect to http://" + options_.target.address() + " within " +
                           std::to_string(timeout.count()) + " ms (is the REST gateway running?)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  void Start(const EventData& event, Done done) override {
    nlohmann::json body = {{"session_id", event.session_id},
                           {"event_id", event.event_id},
                           {"timestamp", event.timestamp},
                           {"grid", Base64Of(event.item)}};
    if (event.item->audio.empty()) {
      body["command"] = event.item->command;
    } else {
      body["audio"] = Base64(event.item->audio);
    }
    if (!options_.ns.empty()) body["namespace"] = options_.ns;
    if (!options_.backend.empty()) body["backend"] = options_.backend;
    if (options_.condition) body["condition"] = std::string(ConditionName(*options_.condition));
    Worker& w = *workers_[std::hash<std::string>{}(event.session_id) % workers_.size()];
    {
      std::lock_guard lock(w.mu);
      if (!w.stopping) {
        w.jobs.push_back({body.dump(), std::move(done)});
        w.cv.notify_one();
        return;
      }
    }
    Outcome o;
    o.error = "CANCELLED";
    o.message = "the load run is shutting down";
    done(std::move(o));
  }

  void Shutdown() override {
    for (auto& w : workers_) {
      std::lock_guard lock(w->mu);
      w->stopping = true;
      w->cv.notify_all();
    }
    for (auto& w : workers_) {
      if (w->thread.joinable()) w->thread.join();
    }
  }

 private:
  struct Job {
    std::string body;
    Done done;
  };
  struct Worker {
    std::mutex mu;
    std::condition_variable cv;
    std::deque<Job> jobs;
    bool stopping = false;
    std::thread thread;
  };

  std::unique_ptr<httplib::Client> MakeClient() const {
    auto c = std::make_unique<httplib::Client>(options_.target.host, options_.target.port);
    c->set_keep_alive(true);
    c->set_connection_timeout(std::chrono::seconds(2));
    const auto d = options_.deadline;
    c->set_read_timeout(std::chrono::duration_cast<std::chrono::seconds>(d).count(),
                        static_cast<time_t>((d % std::chrono::seconds(1)).count() * 1000));
    c->set_write_timeout(std::chrono::duration_cast<std::chrono::seconds>(d).count(),
                         static_cast<time_t>((d % std::chrono::seconds(1)).count() * 1000));
    return c;
  }

  const std::string& Base64Of(const FrameItem* item) {
    std::lock_guard lock(b64_mu_);
    auto it = b64_.find(item);
    if (it == b64_.end()) it = b64_.emplace(item, Base64(item->grid)).first;
    return it->second;
  }

  void Loop(Worker& w) {
    auto client = MakeClient();
    std::unique_lock lock(w.mu);
    while (true) {
      w.cv.wait(lock, [&w] { return w.stopping || !w.jobs.empty(); });
      if (w.jobs.empty()) return;  // stopping and drained
      Job job = std::move(w.jobs.front());
      w.jobs.pop_front();
      const bool cancel = w.stopping;
      lock.unlock();
      if (cancel) {
        Outcome o;
        o.error = "CANCELLED";
        o.message = "the load run is shutting down";
        job.done(std::move(o));
      } else {
        job.done(OutcomeOfResponse(client->Post("/v1/predict", job.body, "application/json")));
      }
      lock.lock();
    }
  }

  DriverOptions options_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::mutex b64_mu_;
  std::unordered_map<const FrameItem*, std::string> b64_;
};

}  // namespace

std::unique_ptr<Driver> MakeRestDriver(const DriverOptions& options) {
  return std::make_unique<RestDriver>(options);
}

}  // namespace locomem::loadgen
