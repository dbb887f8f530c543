// locomem-replay: replays a dataset directory in the reference format
// (data.json + images/<id>.jpg, e.g. written by locomem-synth) through the
// gRPC PredictionService and prints each prediction with its reasoning.
//
//   locomem-replay --target 127.0.0.1:50051 --dataset DIR [--stream] [--session ID] [--limit N]
//
// Without --session each run is a new worker session (replay-<unix time>-<pid>):
// a recording replayed twice into one session would go back in time.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "locomem/logging.h"
#include "locomem/transport/grpc_status.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace {

struct Item {
  std::string id, command, true_mode;
  double timestamp = 0.0;
};

// "HH:MM:SS.mmm" -> seconds; -1 when malformed.
double ParseClock(const std::string& s) {
  int h = 0, m = 0;
  double sec = 0.0;
  if (std::sscanf(s.c_str(), "%d:%d:%lf", &h, &m, &sec) != 3) return -1;
  return h * 3600.0 + m * 60.0 + sec;
}

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

void Print(const locomem::v1::PredictResult& r, const Item& item, bool reasoning) {
  if (r.has_error()) {
    std::printf("[%8.3fs] %-40s -> ERROR %s: %s\n", item.timestamp, ("\"" + item.command + "\"").c_str(),
                r.error().status().c_str(), r.error().message().c_str());
    return;
  }
  const auto& p = r.perception();
  std::printf("[%8.3fs] %-40s -> %-34s conf %.2f clarity %.2f/%.2f%s%s%s%s\n", item.timestamp,
              ("\"" + item.command + "\"").c_str(), p.mode_name().c_str(), p.scores().confidence(),
              r.clarity(), r.threshold(), r.refined() ? " refined" : "",
              r.guard().overridden() ? " GUARD" : "",
              r.guard().needs_confirmation() ? " NEEDS-CONFIRMATION" : "", r.degraded() ? " degraded" : "");
  if (!item.true_mode.empty()) std::printf("            truth: %s\n", item.true_mode.c_str());
  if (reasoning) {
    std::istringstream cot(p.chain_of_thought());
    std::string line;
    while (std::getline(cot, line)) std::printf("            | %s\n", line.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-replay");
  CLI::App app{"locomem-replay: replay a dataset directory through locomem-prediction (gRPC)"};
  std::string target = "127.0.0.1:50051", dataset,
              session = "replay-" +
                        std::to_string(std::chrono::duration_cast<std::chrono::seconds>(
                                           std::chrono::system_clock::now().time_since_epoch())
                                           .count()) +
                        "-" + std::to_string(::getpid());
  bool stream = false, quiet = false;
  int limit = 0;
  double timeout_s = 30;
  app.add_option("--target", target, "gRPC address of locomem-prediction");
  app.add_option("--dataset", dataset, "directory with data.json and images/")->required();
  app.add_option("--session", session, "worker session id (default: a new one per run)");
  app.add_option("--limit", limit, "replay only the first N events (0 = all)");
  app.add_option("--timeout", timeout_s, "per-call deadline, seconds");
  app.add_flag("--stream", stream, "use StreamPredict instead of unary Predict");
  app.add_flag("--no-reasoning", quiet, "print only the one-line summary of each prediction");
  CLI11_PARSE(app, argc, argv);

  std::string text;
  if (!ReadFile(dataset + "/data.json", &text)) {
    std::fprintf(stderr, "locomem-replay: cannot read %s/data.json\n", dataset.c_str());
    return 1;
  }
  const auto doc = nlohmann::json::parse(text, nullptr, false);
  if (!doc.is_array()) {
    std::fprintf(stderr, "locomem-replay: %s/data.json is not a JSON array\n", dataset.c_str());
    return 1;
  }
  std::vector<Item> items;
  for (const auto& e : doc) {
    Item it;
    it.id = e.value("id", "");
    it.command = e.value("command", "");
    it.true_mode = e.value("locomotion_mode", "");
    it.timestamp = ParseClock(e.value("timestamp_start", ""));
    if (it.id.empty() || it.timestamp < 0) {
      std::fprintf(stderr, "locomem-replay: malformed entry in data.json\n");
      return 1;
    }
    items.push_back(std::move(it));
    if (limit > 0 && static_cast<int>(items.size()) >= limit) break;
  }

  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  auto channel = grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
  auto stub = locomem::v1::PredictionService::NewStub(channel);
  auto make_request = [&](const Item& it, locomem::v1::PredictRequest* req) {
    req->set_session_id(session);
    req->set_event_id(it.id);
    req->set_timestamp(it.timestamp);
    req->set_replay(true);  // the recording's own clock (needs role admin)
    req->set_command(it.command);
    if (!ReadFile(dataset + "/images/" + it.id + ".jpg", req->mutable_grid())) {
      std::fprintf(stderr, "locomem-replay: missing image for %s\n", it.id.c_str());
      return false;
    }
    return true;
  };
  const auto deadline = [&] {
    return std::chrono::system_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
  };

  int failures = 0;
  if (!stream) {
    for (const Item& it : items) {
      locomem::v1::PredictRequest req;
      if (!make_request(it, &req)) return 1;
      locomem::v1::PredictResult res;
      grpc::ClientContext ctx;
      ctx.set_deadline(deadline());
      const grpc::Status s = stub->Predict(&ctx, req, &res);
      if (!s.ok()) {
        std::fprintf(stderr, "Predict %s failed: %s\n", it.id.c_str(),
                     locomem::transport::FromGrpcStatus(s).ToString().c_str());
        ++failures;
        continue;
      }
      Print(res, it, !quiet);
    }
  } else {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(timeout_s * 1000 * (1 + items.size()))));
    auto rw = stub->StreamPredict(&ctx);
    for (const Item& it : items) {
      locomem::v1::PredictRequest req;
      if (!make_request(it, &req)) return 1;
      if (!rw->Write(req)) break;
    }
    rw->WritesDone();
    locomem::v1::PredictResult res;
    std::size_t i = 0;
    while (rw->Read(&res)) {
      // One session on this stream: results arrive in the order sent.
      const Item& it = i < items.size() ? items[i] : items.back();
      ++i;
      if (res.has_error()) ++failures;
      Print(res, it, !quiet);
    }
    const grpc::Status s = rw->Finish();
    if (!s.ok()) {
      std::fprintf(stderr, "StreamPredict failed: %s\n",
                   locomem::transport::FromGrpcStatus(s).ToString().c_str());
      return 1;
    }
  }
  std::printf("%zu events replayed through %s (%s), %d failed\n", items.size(), target.c_str(),
              stream ? "StreamPredict" : "Predict", failures);
  return failures == 0 ? 0 : 1;
}
