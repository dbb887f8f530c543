// Sampling a server's resident memory (VmRSS of /proc/PID/status) during a run.
//
// Thread safety: RssSampler runs its own thread; Mark*/Stop/Result may be
// called from one controlling thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "locomem/loadgen/report.h"
#include "locomem/status.h"

namespace locomem::loadgen {

/// VmRSS of a process in KiB. NOT_FOUND when the process does not exist,
/// INTERNAL when the status file has no VmRSS line (e.g. a zombie).
Result<std::int64_t> ReadVmRssKb(int pid);

/// Extracts VmRSS (KiB) from the text of a /proc/PID/status file.
Result<std::int64_t> ParseVmRssKb(const std::string& status_text);

class RssSampler {
 public:
  /// Starts sampling `pid` every `interval`, times relative to `start`.
  RssSampler(int pid, std::chrono::steady_clock::time_point start,
             std::chrono::milliseconds interval = std::chrono::seconds(1));
  ~RssSampler();
  RssSampler(const RssSampler&) = delete;
  RssSampler& operator=(const RssSampler&) = delete;

  /// Takes a sample now and remembers it as the after-warm-up value.
  void MarkWarmupDone();
  /// Takes a final sample and stops the thread; returns the report.
  RssReport Stop();

 private:
  std::int64_t SampleNow();
  void Loop();

  int pid_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::milliseconds interval_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  RssReport report_;
  std::thread thread_;
};

}  // namespace locomem::loadgen
