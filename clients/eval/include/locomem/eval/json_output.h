// The stable JSON outputs of `locomem eval` (schema documented in
// docs/EVALUATION.md; bump kSchemaVersion on any incompatible change).
//
// --json FILE:
//   {schema_version, tool, run:{...}, conditions:[{condition, events, errors,
//    evaluated, accuracy, weighted:{precision,recall,f1}, macro:{...}, brier, ece,
//    by_command_type:{Clear|Vague|Safety-Critical:{f1,precision,recall,accuracy,support}},
//    per_class:{<mode>:{precision,recall,f1,support}}, refined:{count,correct,incorrect,
//    initial_correct,fixed,broken}, guard_overrides, guard:{overrides,fixed,broken},
//    unsafe_transitions, transitions_checked, score_means:{correct:{...},incorrect:{...}},
//    confusion:{labels,matrix}, confusion_by_command_type:{<type>:matrix},
//    latency_ms:{<stage>:{count,mean,p50,p90,p99,max}}}], refinement_comparison:[...]}
//   With --folds: conditions and refinement_comparison are empty and
//   folds:{k, mode, events, blocks[], calibrated_equals_cold, runs[],
//   aggregate:{cold, calibrated, cold_on_calibrated_folds}} (FoldsToJson).
// --predictions FILE: JSONL, one object per event and condition (RecordToJson),
//   plus fold and run with --folds.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "locomem/eval/result.h"
#include "locomem/status.h"

namespace locomem::eval {

inline constexpr int kSchemaVersion = 1;

nlohmann::json SummaryToJson(const ConditionSummary& s);
/// {Clear|Vague|Safety-Critical: {support, f1, precision, recall, accuracy}}, null when no events.
nlohmann::json CommandTypesToJson(const ConditionSummary& s);
/// The "folds" object (folds_json.cc; layout in docs/EVALUATION.md).
nlohmann::json FoldsToJson(const FoldsFigures& f);
nlohmann::json ResultToJson(const EvalResult& r);
nlohmann::json RecordToJson(const EvalRecord& r);

/// Writes via a temp file and rename. INTERNAL with the path on failure.
Status WriteTextFile(const std::filesystem::path& path, const std::string& text);
Status WriteResultJson(const std::filesystem::path& path, const EvalResult& r);
Status WritePredictionsJsonl(const std::filesystem::path& path, const std::vector<EvalRecord>& records);

}  // namespace locomem::eval
