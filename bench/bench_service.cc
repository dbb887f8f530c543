// The prediction service's own overhead: a bare gRPC echo of the same
// payload size (tiny in-bench service) beside Predict on an in-process
// locomem-prediction App (gRPC server, embedded memory on a temp SQLite file,
// local backend), over loopback TCP, one call at a time.
//
// Counters of Service/Predict: the server-reported stage times, the
// perception time (perceive + refine), and
//   overhead_ms          = call latency - perception time (the literal definition:
//                          decoding, embedding and the memory calls count as overhead)
//   service_overhead_ms  = median over calls of call latency - (decode + the pipeline's "total"
//                          stage): what the service adds around the agent's work (transport,
//                          request decoding, validation, queueing, the reply); the mean is
//                          service_overhead_mean_ms
//   handler_overhead_ms  = the part of it inside the server's Predict handler: mean handler
//                          time (the service's gRPC latency metric: request read and parsed,
//                          admission, the event's run, the result converted) minus the agent's
//                          work; the rest is gRPC transport and wake-ups
//   echo_ms              = median latency of the bare echo, measured in the same process
//   matched_echo_ms      = median latency of the same echo whose handler computes for as long as
//                          Predict's server-side work, minus that work: what a bare gRPC call of
//                          that duration pays on this machine (wake-ups after a long handler
//                          cost more than after an instant one)
//   *_vs_echo / *_vs_matched_echo = the ratios.
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <vector>

#include "bench_support.h"
#include "echo.grpc.pb.h"
#include "locomem/prediction/app.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace {

using namespace locomem;
using Clock = std::chrono::steady_clock;

class EchoService final : public bench::BenchEcho::Service {
  grpc::Status Echo(grpc::ServerContext*, const bench::EchoRequest* req, bench::EchoReply* reply) override {
    if (req->busy_us() > 0) {
      const auto until = Clock::now() + std::chrono::microseconds(req->busy_us());
      volatile std::uint64_t spin = 0;
      while (Clock::now() < until) spin = spin + 1;
    }
    reply->mutable_payload()->assign(static_cast<std::size_t>(std::max(0, req->reply_bytes())), 'x');
    return grpc::Status::OK;
  }
};

struct EchoServer {
  EchoService service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  EchoServer() {
    grpc::ServerBuilder b;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    b.SetMaxReceiveMessageSize(64 << 20);
    b.RegisterService(&service);
    server = b.BuildAndStart();
  }
  ~EchoServer() { server->Shutdown(); }
};

std::shared_ptr<grpc::Channel> Channel(int port) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials(),
                                   args);
}

// Sizes of a real exchange, measured once with a Predict call.
struct Sizes {
  std::size_t request = 0;
  std::size_t reply = 0;
};

struct PredictionServer {
  std::filesystem::path dir = bench::FreshTempDir("service");
  std::unique_ptr<prediction::App> app;
  Status status;
  PredictionServer() {
    prediction::PredictionConfig cfg;
    cfg.server.listen = "127.0.0.1:0";
    cfg.server.http_listen = "";
    cfg.memory.address = prediction::MemoryAddress();  // the embedded store
    cfg.memory.embedded.db_path = (dir / "ltm.db").string();
    cfg.agent.backend = agent::BackendKind::kLocal;
    cfg.logging.level = "warn";
    // The level locomem-prediction's main would set from cfg.logging: the App
    // does not touch the process-wide logger, and at the default level every
    // event logs its info line, which this benchmark is not about.
    spdlog::set_level(spdlog::level::warn);
    app = std::make_unique<prediction::App>(cfg);
    status = app->Start();
  }
  ~PredictionServer() {
    app->Shutdown();
    app.reset();
    std::filesystem::remove_all(dir);
  }
};

v1::PredictRequest Request(const bench::BenchEvent& e, std::int64_t n) {
  v1::PredictRequest req;
  req.set_session_id("bench-" + std::to_string(n % 8));
  req.set_timestamp(1000.0 + 2.0 * static_cast<double>(n / 8));
  req.set_command(e.command);
  req.set_grid(e.grid);
  return req;
}

/// Mean seconds of the server's own Predict handler (from reading the request
/// to the status, before the reply is written), from its gRPC latency metric.
double HandlerMeanMs(const prediction::App& app) {
  for (const auto& family : app.metrics().registry()->Collect()) {
    if (family.name != "locomem_grpc_request_duration_seconds") continue;
    for (const auto& m : family.metric) {
      bool predict = false, ok = false;
      for (const auto& l : m.label) {
        predict |= l.name == "method" && l.value == "Predict";
        ok |= l.name == "code" && l.value == "OK";
      }
      if (predict && ok && m.histogram.sample_count > 0)
        return 1000.0 * m.histogram.sample_sum / static_cast<double>(m.histogram.sample_count);
    }
  }
  return 0.0;
}

double EchoMedianMs(bench::BenchEcho::Stub& stub, const Sizes& sizes, int calls, int busy_us = 0) {
  bench::EchoRequest req;
  req.set_busy_us(busy_us);
  req.set_payload(std::string(sizes.request, 'p'));
  req.set_reply_bytes(static_cast<int>(sizes.reply));
  loadgen::Histogram us;
  for (int i = 0; i < calls; ++i) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    bench::EchoReply reply;
    const auto t = Clock::now();
    (void)stub.Echo(&ctx, req, &reply);
    us.Record(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t).count());
  }
  return static_cast<double>(us.ValueAtPercentile(50)) / 1000.0;
}

Sizes MeasureSizes(v1::PredictionService::Stub& stub, const bench::BenchEvent& e) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  v1::PredictResult result;
  const auto req = Request(e, 0);
  (void)stub.Predict(&ctx, req, &result);
  return {req.ByteSizeLong(), result.ByteSizeLong()};
}

void BM_Echo(benchmark::State& state) {
  EchoServer server;
  auto stub = bench::BenchEcho::NewStub(Channel(server.port));
  const auto events = bench::SyntheticEvents(1, 5);
  bench::EchoRequest req;
  // A PredictRequest with a synthetic grid is ~this size; the reply mimics a PredictResult.
  req.set_payload(std::string(events[0].grid.size() + 64, 'p'));
  req.set_reply_bytes(static_cast<int>(state.range(0)));
  loadgen::Histogram us;
  for (auto _ : state) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    bench::EchoReply reply;
    const auto t = Clock::now();
    const auto s = stub->Echo(&ctx, req, &reply);
    us.Record(std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t).count());
    if (!s.ok()) {
      state.SkipWithError(s.error_message().c_str());
      return;
    }
  }
  bench::SetLatencyCounters(state, us);
  state.counters["request_bytes"] = static_cast<double>(req.ByteSizeLong());
}
BENCHMARK(BM_Echo)->Name("Service/Echo")->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Predict(benchmark::State& state) {
  PredictionServer server;
  if (!server.status.ok()) {
    state.SkipWithError(server.status.ToString().c_str());
    return;
  }
  auto stub = v1::PredictionService::NewStub(Channel(server.app->grpc_port()));
  EchoServer echo;
  auto echo_stub = bench::BenchEcho::NewStub(Channel(echo.port));
  const auto events = bench::SyntheticEvents(32, 5);
  const Sizes sizes = MeasureSizes(*stub, events[0]);

  loadgen::Histogram us;
  std::map<std::string, double> stage_ms;
  double perception_ms = 0, overhead_ms = 0, service_ms = 0, work_ms = 0;
  std::vector<double> service_per_call;  // for the median: the echoes are compared by median too
  std::int64_t n = 1;                    // event 0 was used to measure sizes
  for (auto _ : state) {
    const auto req = Request(events[static_cast<std::size_t>(n) % events.size()], n);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::PredictResult result;
    const auto t = Clock::now();
    const auto s = stub->Predict(&ctx, req, &result);
    const double call_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    if (!s.ok()) {
      state.SkipWithError(s.error_message().c_str());
      return;
    }
    us.Record(static_cast<std::int64_t>(call_ms * 1000));
    double perceive = 0, work = 0;
    for (const auto& timing : result.timings()) {
      stage_ms[timing.stage()] += timing.ms();
      if (timing.stage() == "perceive" || timing.stage() == "refine") perceive += timing.ms();
      if (timing.stage() == "total" || timing.stage() == "decode") work += timing.ms();
    }
    perception_ms += perceive;
    overhead_ms += call_ms - perceive;
    service_ms += call_ms - work;
    service_per_call.push_back(call_ms - work);
    work_ms += work;
    ++n;
  }
  const double count = static_cast<double>(n - 1);
  if (count <= 0) return;
  // Includes the call measuring sizes (one in ~800, negligible).
  const double handler_ms = HandlerMeanMs(*server.app);
  const double echo_ms = EchoMedianMs(*echo_stub, sizes, 300);
  const double busy_ms = work_ms / count;
  const double matched_echo_ms =
      EchoMedianMs(*echo_stub, sizes, 300, static_cast<int>(busy_ms * 1000)) - busy_ms;
  bench::SetLatencyCounters(state, us);
  for (const auto& [stage, ms] : stage_ms) state.counters["stage_" + stage + "_ms"] = ms / count;
  state.counters["perception_ms"] = perception_ms / count;
  state.counters["overhead_ms"] = overhead_ms / count;
  // Median against median: a mean would carry the rare slow call (a SQLite
  // checkpoint, a page-fault burst) that the echoes' medians leave out.
  const auto mid = service_per_call.begin() + static_cast<std::ptrdiff_t>(service_per_call.size() / 2);
  std::nth_element(service_per_call.begin(), mid, service_per_call.end());
  const double service_median_ms = *mid;
  state.counters["service_overhead_ms"] = service_median_ms;
  state.counters["service_overhead_mean_ms"] = service_ms / count;
  state.counters["handler_overhead_ms"] = handler_ms - work_ms / count;
  state.counters["handler_overhead_vs_echo"] = (handler_ms - work_ms / count) / echo_ms;
  state.counters["echo_ms"] = echo_ms;
  state.counters["matched_echo_ms"] = matched_echo_ms;
  state.counters["overhead_vs_echo"] = overhead_ms / count / echo_ms;
  state.counters["service_overhead_vs_echo"] = service_median_ms / echo_ms;
  state.counters["service_overhead_vs_matched_echo"] = service_median_ms / matched_echo_ms;
  state.counters["request_bytes"] = static_cast<double>(sizes.request);
  state.counters["reply_bytes"] = static_cast<double>(sizes.reply);
}
BENCHMARK(BM_Predict)->Name("Service/Predict")->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  return locomem::bench::RunBenchmarks(argc, argv);
}
