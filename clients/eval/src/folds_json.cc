// The "folds" object of --json (docs/EVALUATION.md, "Cross-validation").
#include "locomem/eval/json_output.h"

namespace locomem::eval {
namespace {

using nlohmann::json;

// The figures of one condition in one run (or pooled over runs).
json FiguresToJson(const ConditionSummary& s) {
  return {{"events", s.events},
          {"errors", s.errors},
          {"evaluated", s.evaluated},
          {"accuracy", s.accuracy},
          {"weighted",
           {{"precision", s.weighted.precision}, {"recall", s.weighted.recall}, {"f1", s.weighted.f1}}},
          {"brier", s.brier},
          {"ece", s.ece},
          {"by_command_type", CommandTypesToJson(s)},
          {"unsafe_transitions", s.unsafe_transitions},
          {"transitions_checked", s.transitions_checked}};
}

// Undefined (no fold has the figure, e.g. a command type without events): null, not 0.
json SpreadToJson(const Spread& s) {
  if (s.folds == 0) return {{"mean", nullptr}, {"sd", nullptr}, {"folds", 0}};
  return {{"mean", s.mean}, {"sd", s.sd}, {"folds", s.folds}};
}

json AggregateToJson(const FoldAggregate& a) {
  json by_type = json::object();
  for (int i = 0; i < kCommandTypeCount; ++i) {
    const auto t = static_cast<std::size_t>(i);
    by_type[std::string(CommandTypeName(static_cast<CommandType>(i)))] = {
        {"f1", SpreadToJson(a.f1_by_type[t])}, {"accuracy", SpreadToJson(a.accuracy_by_type[t])}};
  }
  return {{"folds", a.folds},
          {"accuracy", SpreadToJson(a.accuracy)},
          {"weighted_f1", SpreadToJson(a.weighted_f1)},
          {"brier", SpreadToJson(a.brier)},
          {"ece", SpreadToJson(a.ece)},
          {"unsafe_transitions", SpreadToJson(a.unsafe_transitions)},
          {"by_command_type", by_type},
          {"pooled", FiguresToJson(a.pooled)}};
}

json AggregatesToJson(const std::vector<FoldAggregate>& list) {
  json out = json::object();
  for (const FoldAggregate& a : list) out[a.condition] = AggregateToJson(a);
  return out;
}

}  // namespace

json FoldsToJson(const FoldsFigures& f) {
  json blocks = json::array();
  for (const FoldBlockInfo& b : f.blocks) {
    blocks.push_back({{"fold", b.fold},
                      {"first_index", b.block.begin},
                      {"end_index", b.block.end},
                      {"events", b.block.size()},
                      {"first_id", b.first_id},
                      {"last_id", b.last_id},
                      {"first_start_s", b.first_start},
                      {"last_start_s", b.last_start}});
  }
  json runs = json::array();
  for (const FoldRunFigures& r : f.runs) {
    json figures = json::object();
    for (const ConditionSummary& s : r.conditions) figures[s.condition] = FiguresToJson(s);
    runs.push_back({{"fold", r.info.fold},
                    {"run", r.info.run},
                    {"conditions", r.info.conditions},
                    {"calibration_blocks", r.info.calibration_blocks},
                    {"calibration_events", r.info.calibration_events},
                    {"duration_s", r.info.duration_s},
                    {"figures", figures}});
  }
  return {{"k", f.plan.k},
          {"mode", std::string(FoldsModeName(f.plan.mode))},
          {"events", f.events},
          {"blocks", blocks},
          {"calibrated_equals_cold", f.calibrated_equals_cold},
          {"runs", runs},
          {"aggregate",
           {{"cold", AggregatesToJson(f.cold)},
            {"calibrated", AggregatesToJson(f.calibrated)},
            {"cold_on_calibrated_folds", AggregatesToJson(f.cold_on_calibrated_folds)}}}};
}

}  // namespace locomem::eval
