#include "locomem/prediction/inputs_pruner.h"

#include <spdlog/spdlog.h>

#include "locomem/memory/decision_log.h"

namespace locomem::prediction {

InputsPruner::InputsPruner(memory::DecisionLogOpener open, memory::InputRetention retention,
                           std::chrono::seconds interval, PredictionMetrics& metrics)
    : open_(std::move(open)), retention_(retention), interval_(interval), metrics_(metrics) {
  thread_ = std::thread([this] { Loop(); });
}

InputsPruner::~InputsPruner() {
  {
    std::lock_guard lock(stop_mu_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  thread_.join();
}

Result<memory::InputsPruned> InputsPruner::PruneOnce() {
  std::lock_guard pass(pass_mu_);
  LOCOMEM_ASSIGN_OR_RETURN(auto log, open_());
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  LOCOMEM_ASSIGN_OR_RETURN(const memory::InputsPruned pruned, log->PruneInputs(retention_, now));
  metrics_.CountInputsPruned("age", pruned.by_age);
  metrics_.CountInputsPruned("size", pruned.by_size);
  if (pruned.by_age + pruned.by_size > 0) {
    spdlog::info(
        "decision inputs pruned: {} past decisions.retention_days ({}), {} beyond decisions.inputs_max_mb "
        "({} MiB), {} bytes; {} kept ({} bytes)",
        pruned.by_age, retention_.retention_days, pruned.by_size, retention_.max_bytes >> 20, pruned.bytes,
        pruned.kept, pruned.kept_bytes);
  }
  return pruned;
}

void InputsPruner::Loop() {
  std::unique_lock lock(stop_mu_);
  do {
    lock.unlock();
    if (auto pass = PruneOnce(); !pass.ok())
      spdlog::warn("decision inputs not pruned: {}", pass.status().ToString());
    lock.lock();
  } while (!stop_cv_.wait_for(lock, interval_, [&] { return stop_; }));
}

}  // namespace locomem::prediction
