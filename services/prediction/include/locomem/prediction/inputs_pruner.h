// Prunes the decision inputs kept beside the records in the embedded
// memory's LTM database, a SQLite file or PostgreSQL
// (decisions.keep_inputs, docs/DECISIONS.md): at start and every
// `interval`, those past the retention and then the oldest beyond the size
// cap. Each pass that removes something is logged; the counts go to
// locomem_decision_inputs_pruned_total{reason}.
//
// It reads and writes through its own connection (beside the store's
// writer: SQLite's WAL, or PostgreSQL's concurrency, lets both proceed). Thread safety: PruneOnce may be
// called from any thread; the destructor stops the pass thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "locomem/memory/decision_inputs.h"
#include "locomem/prediction/prediction_metrics.h"
#include "locomem/status.h"

namespace locomem::prediction {

class InputsPruner {
 public:
  /// Starts the pass thread; `metrics` must outlive the pruner.
  /// `open` makes the reader each pass prunes through (a fresh one per pass).
  InputsPruner(memory::DecisionLogOpener open, memory::InputRetention retention,
               std::chrono::seconds interval, PredictionMetrics& metrics);
  ~InputsPruner();
  InputsPruner(const InputsPruner&) = delete;
  InputsPruner& operator=(const InputsPruner&) = delete;

  /// One pass now.
  Result<memory::InputsPruned> PruneOnce();

 private:
  void Loop();

  const memory::DecisionLogOpener open_;
  const memory::InputRetention retention_;
  const std::chrono::seconds interval_;
  PredictionMetrics& metrics_;
  std::mutex pass_mu_;  // one pass at a time
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  bool stop_ = false;  // guarded by stop_mu_
  std::thread thread_;
};

}  // namespace locomem::prediction
