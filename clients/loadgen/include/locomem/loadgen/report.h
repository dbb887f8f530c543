// Collecting the outcome of every event of a load run and reporting it.
//
// Latency of an event = time its answer arrived - time it was DUE by the
// schedule (not the time it was actually sent), so client-side queueing and
// server-side queueing both count (no coordinated omission).
//
// Thread safety: Recorder's methods may be called concurrently (one mutex;
// recording is a few increments). Report is a plain value.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "locomem/loadgen/histogram.h"
#include "locomem/loadgen/schedule.h"

namespace locomem::loadgen {

/// What one event ended with, as reported by a driver.
struct Outcome {
  bool ok = false;
  std::string error;      ///< status name when !ok ("UNAVAILABLE", "HTTP_503", "TRANSPORT", ...)
  std::string message;    ///< first message seen for this error kind is kept in the report
  bool degraded = false;  ///< server answered in NoMem because memory was unreachable
  bool refined = false;   ///< server refined the event with LTM
  int revisions = 0;      ///< later revisions received for this event (cascade)
};

struct LatencySummary {
  std::int64_t count = 0;
  double min_ms = 0, mean_ms = 0, p50_ms = 0, p90_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;
};

struct RssSample {
  double t_s = 0.0;  ///< seconds since the run started
  std::int64_t kb = 0;
};

struct RssReport {
  std::int64_t start_kb = 0;
  std::int64_t after_warmup_kb = 0;
  std::int64_t end_kb = 0;
  std::int64_t max_kb = 0;
  std::vector<RssSample> samples;
};

/// Everything a run produced. `config` is copied into the JSON as given.
struct Report {
  nlohmann::json config = nlohmann::json::object();
  std::int64_t scheduled = 0;  ///< events in the schedule
  std::int64_t sent = 0;
  std::int64_t completed = 0;  ///< answered (OK or error)
  std::int64_t ok = 0;
  std::int64_t unfinished = 0;                        ///< still unanswered when the run stopped waiting
  std::map<std::string, std::int64_t> errors;         ///< by status name, all events
  std::map<std::string, std::string> error_examples;  ///< first message per status name
  std::int64_t degraded = 0;
  std::int64_t refined = 0;
  std::int64_t revisions = 0;
  // Measured part (events due after the warm-up).
  std::int64_t measured_ok = 0;
  std::int64_t measured_errors = 0;
  double measured_window_s = 0.0;  ///< from the end of the warm-up to the last measured answer
  double throughput_eps = 0.0;     ///< measured_ok / measured_window_s
  double offered_rate_eps = 0.0;   ///< the schedule's total rate
  double max_send_lag_ms = 0.0;    ///< worst lateness of the client's own dispatcher
  LatencySummary latency;          ///< measured OK events
  /// Measured events answered with an error (shed, refused): how fast the "no" came.
  LatencySummary error_latency;
  /// The same errors, timed from the moment the call was made rather than
  /// from the event's due time: the server's "no" without the time the event
  /// waited in this client for its session's previous answer.
  LatencySummary error_call_latency;
  std::optional<RssReport> rss;  ///< when --server-pid was given
  double elapsed_s = 0.0;        ///< wall time of the whole run
};

/// Milliseconds summary of a histogram of microseconds.
LatencySummary Summarize(const Histogram& micros);

/// The report as JSON. Keys (stable, tests rely on them): config, scheduled,
/// sent, completed, ok, unfinished, errors {name: count}, error_examples,
/// degraded, refined, revisions, measured {ok, errors, window_s,
/// throughput_eps, offered_rate_eps}, latency_ms {count, min, mean, p50, p90,
/// p99, p99_9, max}, error_latency_ms {the same keys, for measured events
/// answered with an error}, error_call_latency_ms {the same, timed from the
/// call}, max_send_lag_ms, elapsed_s, and rss_kb {start,
/// after_warmup, end, max, samples [[t_s, kb], ...]} when RSS was sampled.
nlohmann::json ToJson(const Report& r);
/// A human-readable multi-line summary.
std::string ToText(const Report& r);

class Recorder {
 public:
  /// Called by the dispatcher when an event is handed to the driver.
  void OnSent(double lag_ms);
  /// Called once per event with its outcome and latency (microseconds from
  /// due time), and `call_us` (microseconds from the call).
  void OnDone(const Slot& slot, const Outcome& outcome, std::int64_t latency_us, std::int64_t call_us,
              double answered_at_s);
  /// Called for additional revisions that arrive after an event completed.
  void OnLateRevision();

  /// Fills the counters of `r` (leaves config, rss, elapsed to the caller).
  void Fill(Report& r, double warmup_s) const;
  [[nodiscard]] std::int64_t completed() const;

 private:
  mutable std::mutex mu_;
  Histogram measured_;
  Histogram measured_errors_latency_;
  Histogram measured_errors_call_latency_;
  std::int64_t sent_ = 0, completed_ = 0, ok_ = 0, degraded_ = 0, refined_ = 0, revisions_ = 0;
  std::int64_t measured_ok_ = 0, measured_errors_ = 0;
  double last_measured_answer_s_ = 0.0;
  double max_lag_ms_ = 0.0;
  std::map<std::string, std::int64_t> errors_;
  std::map<std::string, std::string> examples_;
};

}  // namespace locomem::loadgen
