#include "locomem/loadgen/rss.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace locomem::loadgen {

Result<std::int64_t> ParseVmRssKb(const std::string& status_text) {
  std::istringstream in(status_text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.starts_with("VmRSS:")) continue;
    std::istringstream fields(line.substr(6));
    std::int64_t kb = -1;
    std::string unit;
    fields >> kb >> unit;
    if (kb < 0 || unit != "kB") return Internal("unexpected VmRSS line: '" + line + "'");
    return kb;
  }
  return Internal("no VmRSS line in the process status");
}

Result<std::int64_t> ReadVmRssKb(int pid) {
  const std::string path = "/proc/" + std::to_string(pid) + "/status";
  std::ifstream in(path);
  if (!in) return NotFound("no process " + std::to_string(pid) + " (" + path + " cannot be read)");
  std::ostringstream buf;
  buf << in.rdbuf();
  auto kb = ParseVmRssKb(buf.str());
  if (!kb.ok()) return kb.status().WithContext(path);
  return kb;
}

RssSampler::RssSampler(int pid, std::chrono::steady_clock::time_point start,
                       std::chrono::milliseconds interval)
    : pid_(pid), start_(start), interval_(interval) {
  report_.start_kb = SampleNow();
  thread_ = std::thread([this] { Loop(); });
}

RssSampler::~RssSampler() {
  if (thread_.joinable()) Stop();
}

std::int64_t RssSampler::SampleNow() {
  const auto kb = ReadVmRssKb(pid_);
  const std::int64_t value = kb.ok() ? *kb : 0;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::lock_guard lock(mu_);
  if (value > 0) {
    report_.samples.push_back({std::max(0.0, t), value});
    report_.max_kb = std::max(report_.max_kb, value);
  }
  return value;
}

void RssSampler::Loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (cv_.wait_for(lock, interval_, [this] { return stop_; })) break;
    lock.unlock();
    SampleNow();
    lock.lock();
  }
}

void RssSampler::MarkWarmupDone() {
  const std::int64_t kb = SampleNow();
  std::lock_guard lock(mu_);
  report_.after_warmup_kb = kb;
}

RssReport RssSampler::Stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  const std::int64_t kb = SampleNow();
  std::lock_guard lock(mu_);
  report_.end_kb = kb;
  if (report_.after_warmup_kb == 0) report_.after_warmup_kb = report_.start_kb;
  return report_;
}

}  // namespace locomem::loadgen
