// locomem-loadgen: open-loop load against locomem-prediction (gRPC unary,
// gRPC streaming or REST), with latency percentiles, errors by status, and
// the server's resident memory over time.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <random>

#include "locomem/condition.h"
#include "locomem/loadgen/driver.h"
#include "locomem/loadgen/frame_source.h"
#include "locomem/loadgen/rss.h"
#include "locomem/loadgen/runner.h"
#include "locomem/loadgen/target.h"
#include "locomem/logging.h"

namespace {

using namespace locomem::loadgen;

struct Args {
  std::string target;
  int sessions = 10;
  double rate = 1.0;
  std::optional<double> total_rate;
  double duration = 10.0;
  std::optional<std::int64_t> count;
  double warmup = 0.0;
  bool unary = false, stream = false, rest = false;
  std::string data;
  std::string audio;
  std::size_t frames = 64;
  std::uint64_t seed = 1;
  int deadline_ms = 5000;
  int connections = 0;
  int drain_ms = 10000;
  int connect_timeout_ms = 10000;
  int server_pid = 0;
  bool json = false;
  bool allow_remote = false;
  bool fail_on_error = false;
  std::string ns, backend, condition;
};

std::string RunPrefix() {
  std::random_device rd;
  char buf[32];
  std::snprintf(buf, sizeof buf, "lg%08x-", static_cast<unsigned>(rd()));
  return buf;
}

int Fail(const locomem::Status& s, int code) {
  std::cerr << "locomem-loadgen: " << s.ToString() << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-loadgen");
  Args a;
  CLI::App app{"locomem-loadgen: open-loop load generator for locomem-prediction"};
  app.add_option("--target", a.target, "HOST:PORT of the gRPC server (or of the REST gateway with --rest)")
      ->required();
  app.add_option("--sessions", a.sessions, "simulated worker sessions")->check(CLI::PositiveNumber);
  app.add_option("--rate", a.rate, "events per second per session");
  app.add_option("--total-rate", a.total_rate, "events per second over all sessions (overrides --rate)");
  auto* duration = app.add_option("--duration", a.duration, "seconds of measured load (after --warmup)");
  app.add_option("--count", a.count, "stop after this many events in total");
  app.add_option("--warmup", a.warmup, "seconds of load before measuring starts");
  auto* unary = app.add_flag("--unary", a.unary, "gRPC unary Predict (default)");
  auto* stream = app.add_flag("--stream", a.stream, "gRPC StreamPredict");
  auto* rest = app.add_flag("--rest", a.rest, "REST POST /v1/predict");
  unary->excludes(stream)->excludes(rest);
  stream->excludes(rest);
  app.add_option("--data", a.data, "dataset directory (data.json + images/); default: generated frames");
  app.add_option("--audio", a.audio,
                 "utterance file, or a directory of them (<event id>.wav matches --data's events; "
                 "others rotate), sent instead of the command text");
  app.add_option("--frames", a.frames, "distinct events to load or generate")->check(CLI::PositiveNumber);
  app.add_option("--seed", a.seed, "seed of the generated frames");
  app.add_option("--deadline-ms", a.deadline_ms, "per-event deadline")->check(CLI::PositiveNumber);
  app.add_option(
      "--connections", a.connections,
      "gRPC channels / streams / HTTP connections (default: min(sessions, 8), REST: min(sessions, 32))");
  app.add_option("--drain-ms", a.drain_ms, "how long to wait for answers after the last event is due");
  app.add_option("--connect-timeout-ms", a.connect_timeout_ms, "how long to wait for the server to accept");
  app.add_option("--server-pid", a.server_pid, "sample this process's VmRSS every second");
  app.add_option("--namespace", a.ns, "LTM namespace sent with every event");
  app.add_option("--backend", a.backend, "perception backend sent with every event");
  app.add_option("--condition", a.condition, locomem::AcceptedConditionNames() + " (default: the server's)");
  app.add_flag("--json", a.json, "print the report as JSON");
  app.add_flag("--allow-remote", a.allow_remote, "allow a target that is not a loopback address");
  app.add_flag("--fail-on-error", a.fail_on_error, "exit 1 when any event failed or stayed unanswered");
  CLI11_PARSE(app, argc, argv);

  // Read by the one condition name table, so the names are those the service accepts.
  std::optional<locomem::Condition> condition;
  if (!a.condition.empty()) {
    auto c = locomem::ParseCondition(a.condition, "--condition");
    if (!c.ok()) return Fail(c.status(), 2);
    condition = *c;
  }

  auto target = ParseTarget(a.target);
  if (!target.ok()) return Fail(target.status(), 2);
  if (auto s = CheckTargetAllowed(*target, a.allow_remote); !s.ok()) return Fail(s, 2);

  RunOptions run;
  run.schedule.sessions = a.sessions;
  run.schedule.rate_per_session = a.total_rate ? *a.total_rate / a.sessions : a.rate;
  run.schedule.warmup_s = a.warmup;
  run.schedule.count = a.count;
  // With only --count, run as long as the count needs.
  run.schedule.duration_s =
      (a.count && duration->count() == 0 && run.schedule.rate_per_session > 0)
          ? static_cast<double>(*a.count) / (run.schedule.rate_per_session * a.sessions) + 1.0
          : a.duration;
  if (auto s = ValidateSchedule(run.schedule); !s.ok()) return Fail(s, 2);
  run.session_prefix = RunPrefix();
  run.base_timestamp =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  run.drain = std::chrono::milliseconds(a.drain_ms);
  run.server_pid = a.server_pid;
  if (a.server_pid > 0) {
    if (auto rss = ReadVmRssKb(a.server_pid); !rss.ok()) return Fail(rss.status(), 2);
  }

  std::vector<FrameItem> items;
  if (!a.data.empty()) {
    auto loaded = LoadDatasetFrames(a.data, a.frames);
    if (!loaded.ok()) return Fail(loaded.status(), 2);
    items = std::move(*loaded);
  } else {
    items = GenerateFrames(a.frames, a.seed);
  }
  if (items.empty()) return Fail(locomem::Internal("no frames could be generated"), 2);
  std::size_t utterances = 0;
  if (!a.audio.empty()) {
    auto attached = AttachAudio(items, a.audio);
    if (!attached.ok()) return Fail(attached.status(), 2);
    utterances = *attached;
  }

  const std::string mode = a.rest ? "rest" : a.stream ? "stream" : "unary";
  DriverOptions d;
  d.target = *target;
  d.connections = a.connections > 0 ? a.connections : std::min(a.sessions, a.rest ? 32 : 8);
  d.deadline = std::chrono::milliseconds(a.deadline_ms);
  d.ns = a.ns;
  d.backend = a.backend;
  d.condition = condition;
  std::unique_ptr<Driver> driver = a.rest     ? MakeRestDriver(d)
                                   : a.stream ? MakeStreamDriver(d)
                                              : MakeUnaryDriver(d);
  if (auto s = driver->Connect(std::chrono::milliseconds(a.connect_timeout_ms)); !s.ok()) return Fail(s, 1);

  Report report = RunLoad(run, *driver, items);
  report.config = {{"target", target->address()},
                   {"mode", mode},
                   {"sessions", a.sessions},
                   {"rate_per_session", run.schedule.rate_per_session},
                   {"total_rate", run.schedule.rate_per_session * a.sessions},
                   {"duration_s", run.schedule.duration_s},
                   {"warmup_s", a.warmup},
                   {"count", a.count ? nlohmann::json(*a.count) : nlohmann::json(nullptr)},
                   {"connections", d.connections},
                   {"deadline_ms", a.deadline_ms},
                   {"frames", items.size()},
                   {"frame_source", a.data.empty() ? std::string("generated:") + GeneratorName() : a.data},
                   {"server_pid", a.server_pid},
                   {"audio", a.audio.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.audio)},
                   {"utterances", utterances}};
  if (a.json) {
    std::cout << ToJson(report).dump(2) << "\n";
  } else {
    std::cout << "locomem-loadgen " << mode << " -> " << target->address() << ": " << a.sessions
              << " sessions x " << run.schedule.rate_per_session << " events/s for "
              << run.schedule.duration_s << " s (+" << a.warmup << " s warm-up)\n"
              << ToText(report);
  }
  const bool failed = !report.errors.empty() || report.unfinished > 0;
  return a.fail_on_error && failed ? 1 : 0;
}
