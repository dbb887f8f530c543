// Test/dev support: replaying a labelled walk through the real Pipeline
// (local backend, EmbeddedMemory over SQLite, the default embedders) and the
// metrics of docs/METHOD.md (weighted P/R/F1, per command type, Brier, ECE).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/pipeline.h"
#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::local_eval {

struct EvalRecord {
  std::string command;
  std::string command_type;
  Mode truth = Mode::kLevelGround;
  Mode predicted = Mode::kLevelGround;
  double confidence = 0.0;
  double vagueness = 0.0;
  double discrepancy = 0.0;
  std::string chain_of_thought;
  std::vector<std::pair<double, double>> hit_similarities;  ///< (text, image) of retrieved events
  bool refined = false;
  LabelSource label_source = LabelSource::kPrediction;
  double predict_ms = 0.0;  ///< whole Pipeline::Predict (embeddings, SQLite, backend)
  double decode_ms = 0.0;   ///< decoding the grid
};

struct EvalMetrics {
  std::size_t n = 0;
  double accuracy = 0.0, precision = 0.0, recall = 0.0, f1 = 0.0;  ///< support-weighted
  double brier = 0.0, ece = 0.0;
  std::map<std::string, double> type_accuracy;
  std::map<std::string, std::size_t> type_count;
  std::size_t refined = 0;
  double mean_predict_ms = 0.0, mean_decode_ms = 0.0;
};

EvalMetrics ComputeMetrics(const std::vector<EvalRecord>& records);
std::string FormatMetrics(const EvalMetrics& m);

struct RunOptions {
  agent::Condition condition = agent::Condition::kStmLtm;
  /// Import the first N events as a labelled calibration walk, then replay
  /// the remaining events (nullopt: cold start, replay all).
  std::optional<std::size_t> calibrate_first;
  /// Replay only the events [first, second) of the walk (a fold's block).
  std::optional<std::pair<std::size_t, std::size_t>> replay_range;
  /// With replay_range: first import every event outside it (calibrate_all_but)
  /// or only those before it (calibrate_before) as a labelled walk.
  bool calibrate_all_but = false;
  bool calibrate_before = false;
  bool guard = true;
  agent::local::LocalBackendConfig backend;
  std::string db_path = ":memory:";
};

/// Replays DIR in time order as one session.
Result<std::vector<EvalRecord>> RunWalk(const std::string& dir, const RunOptions& opts);

}  // namespace locomem::local_eval
