#include "locomem/loadgen/report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace locomem::loadgen {
namespace {
double Ms(std::int64_t us) {
  return static_cast<double>(us) / 1000.0;
}

nlohmann::json LatencyJson(const LatencySummary& l) {
  return {{"count", l.count}, {"min", l.min_ms}, {"mean", l.mean_ms},  {"p50", l.p50_ms},
          {"p90", l.p90_ms},  {"p99", l.p99_ms}, {"p99_9", l.p999_ms}, {"max", l.max_ms}};
}
}  // namespace

LatencySummary Summarize(const Histogram& h) {
  LatencySummary s;
  s.count = h.count();
  if (s.count == 0) return s;
  s.min_ms = Ms(h.min());
  s.mean_ms = h.mean() / 1000.0;
  s.p50_ms = Ms(h.ValueAtPercentile(50));
  s.p90_ms = Ms(h.ValueAtPercentile(90));
  s.p99_ms = Ms(h.ValueAtPercentile(99));
  s.p999_ms = Ms(h.ValueAtPercentile(99.9));
  s.max_ms = Ms(h.max());
  return s;
}

nlohmann::json ToJson(const Report& r) {
  nlohmann::json j;
  j["config"] = r.config;
  j["scheduled"] = r.scheduled;
  j["sent"] = r.sent;
  j["completed"] = r.completed;
  j["ok"] = r.ok;
  j["unfinished"] = r.unfinished;
  j["errors"] = nlohmann::json::object();
  for (const auto& [k, v] : r.errors) j["errors"][k] = v;
  j["error_examples"] = nlohmann::json::object();
  for (const auto& [k, v] : r.error_examples) j["error_examples"][k] = v;
  j["degraded"] = r.degraded;
  j["refined"] = r.refined;
  j["revisions"] = r.revisions;
  j["measured"] = {{"ok", r.measured_ok},
                   {"errors", r.measured_errors},
                   {"window_s", r.measured_window_s},
                   {"throughput_eps", r.throughput_eps},
                   {"offered_rate_eps", r.offered_rate_eps}};
  j["latency_ms"] = LatencyJson(r.latency);
  j["error_latency_ms"] = LatencyJson(r.error_latency);
  j["error_call_latency_ms"] = LatencyJson(r.error_call_latency);
  j["max_send_lag_ms"] = r.max_send_lag_ms;
  j["elapsed_s"] = r.elapsed_s;
  if (r.rss) {
    nlohmann::json samples = nlohmann::json::array();
    for (const RssSample& s : r.rss->samples) samples.push_back({s.t_s, s.kb});
    j["rss_kb"] = {{"start", r.rss->start_kb},
                   {"after_warmup", r.rss->after_warmup_kb},
                   {"end", r.rss->end_kb},
                   {"max", r.rss->max_kb},
                   {"samples", samples}};
  }
  return j;
}

std::string ToText(const Report& r) {
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "events: scheduled %lld, sent %lld, answered %lld (ok %lld), unfinished %lld\n",
                static_cast<long long>(r.scheduled), static_cast<long long>(r.sent),
                static_cast<long long>(r.completed), static_cast<long long>(r.ok),
                static_cast<long long>(r.unfinished));
  o << buf;
  std::snprintf(buf, sizeof buf,
                "measured: %lld ok, %lld errors over %.2f s -> %.1f events/s (offered %.1f events/s)\n",
                static_cast<long long>(r.measured_ok), static_cast<long long>(r.measured_errors),
                r.measured_window_s, r.throughput_eps, r.offered_rate_eps);
  o << buf;
  const LatencySummary& l = r.latency;
  std::snprintf(
      buf, sizeof buf,
      "latency ms: p50 %.2f  p90 %.2f  p99 %.2f  p99.9 %.2f  max %.2f  (mean %.2f, min %.2f, n=%lld)\n",
      l.p50_ms, l.p90_ms, l.p99_ms, l.p999_ms, l.max_ms, l.mean_ms, l.min_ms,
      static_cast<long long>(l.count));
  o << buf;
  if (const LatencySummary& e = r.error_latency; e.count > 0) {
    std::snprintf(buf, sizeof buf, "error answers ms: p50 %.2f  p99 %.2f  max %.2f  (n=%lld)\n", e.p50_ms,
                  e.p99_ms, e.max_ms, static_cast<long long>(e.count));
    o << buf;
    const LatencySummary& c = r.error_call_latency;
    std::snprintf(buf, sizeof buf, "error answers from the call ms: p50 %.2f  p99 %.2f  max %.2f\n", c.p50_ms,
                  c.p99_ms, c.max_ms);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "degraded %lld, refined %lld, revisions %lld, worst send lag %.2f ms\n",
                static_cast<long long>(r.degraded), static_cast<long long>(r.refined),
                static_cast<long long>(r.revisions), r.max_send_lag_ms);
  o << buf;
  if (r.errors.empty()) {
    o << "errors: none\n";
  } else {
    o << "errors:\n";
    for (const auto& [k, v] : r.errors) {
      o << "  " << k << ": " << v;
      if (const auto it = r.error_examples.find(k); it != r.error_examples.end())
        o << " (" << it->second << ")";
      o << "\n";
    }
  }
  if (r.rss) {
    std::snprintf(buf, sizeof buf, "server RSS KiB: start %lld, after warm-up %lld, end %lld, max %lld\n",
                  static_cast<long long>(r.rss->start_kb), static_cast<long long>(r.rss->after_warmup_kb),
                  static_cast<long long>(r.rss->end_kb), static_cast<long long>(r.rss->max_kb));
    o << buf;
  }
  return o.str();
}

void Recorder::OnSent(double lag_ms) {
  std::lock_guard lock(mu_);
  ++sent_;
  max_lag_ms_ = std::max(max_lag_ms_, lag_ms);
}

void Recorder::OnDone(const Slot& slot, const Outcome& outcome, std::int64_t latency_us, std::int64_t call_us,
                      double answered_at_s) {
  std::lock_guard lock(mu_);
  ++completed_;
  revisions_ += outcome.revisions;
  if (outcome.ok) {
    ++ok_;
    if (outcome.degraded) ++degraded_;
    if (outcome.refined) ++refined_;
  } else {
    const std::string name = outcome.error.empty() ? "UNKNOWN" : outcome.error;
    ++errors_[name];
    if (!examples_.contains(name) && !outcome.message.empty())
      examples_[name] = outcome.message.substr(0, 300);
  }
  if (!slot.measured) return;
  last_measured_answer_s_ = std::max(last_measured_answer_s_, answered_at_s);
  if (outcome.ok) {
    ++measured_ok_;
    measured_.Record(latency_us);
  } else {
    ++measured_errors_;
    measured_errors_latency_.Record(latency_us);
    measured_errors_call_latency_.Record(call_us);
  }
}

void Recorder::OnLateRevision() {
  std::lock_guard lock(mu_);
  ++revisions_;
}

std::int64_t Recorder::completed() const {
  std::lock_guard lock(mu_);
  return completed_;
}

void Recorder::Fill(Report& r, double warmup_s) const {
  std::lock_guard lock(mu_);
  r.sent = sent_;
  r.completed = completed_;
  r.ok = ok_;
  r.errors = errors_;
  r.error_examples = examples_;
  r.degraded = degraded_;
  r.refined = refined_;
  r.revisions = revisions_;
  r.measured_ok = measured_ok_;
  r.measured_errors = measured_errors_;
  r.measured_window_s = std::max(0.0, last_measured_answer_s_ - warmup_s);
  r.throughput_eps = r.measured_window_s > 0 ? static_cast<double>(measured_ok_) / r.measured_window_s : 0.0;
  r.max_send_lag_ms = max_lag_ms_;
  r.latency = Summarize(measured_);
  r.error_latency = Summarize(measured_errors_latency_);
  r.error_call_latency = Summarize(measured_errors_call_latency_);
}

}  // namespace locomem::loadgen
