// Runs a load: walks the open-loop schedule, hands each due event to the
// driver, keeps one event in flight per session (a session's next event is
// sent as soon as its previous one is answered, but its latency still counts
// from its due time), waits for the answers and builds the report.
//
// Thread safety: Run is a blocking call; one run at a time per Runner.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "locomem/loadgen/driver.h"
#include "locomem/loadgen/frame_source.h"
#include "locomem/loadgen/report.h"
#include "locomem/loadgen/schedule.h"

namespace locomem::loadgen {

struct RunOptions {
  ScheduleConfig schedule;
  /// Session ids are `session_prefix + session number`; a fresh prefix per run
  /// keeps runs against the same server from sharing sessions.
  std::string session_prefix = "loadgen-";
  /// Capture time of the run's start (the schedule's offsets are added to it).
  double base_timestamp = 0.0;
  /// How long to wait for the last answers after the last event is due.
  std::chrono::milliseconds drain{10000};
  int server_pid = 0;  ///< > 0: sample its VmRSS every second
};

/// The event of a slot: session `prefix + session`, event id
/// `prefix + session + "-" + sequence`, timestamp base + offset, and the
/// frame item (session + sequence) mod items.size().
EventData EventFor(const Slot& slot, const RunOptions& options, const std::vector<FrameItem>& items);

/// Runs the schedule against `driver` (already connected) and returns the
/// report (config left empty for the caller). `items` must not be empty.
Report RunLoad(const RunOptions& options, Driver& driver, const std::vector<FrameItem>& items);

}  // namespace locomem::loadgen
