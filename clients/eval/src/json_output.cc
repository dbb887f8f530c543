#include "locomem/eval/json_output.h"

#include <fstream>
#include <system_error>

namespace locomem::eval {
namespace {

using nlohmann::json;

json Averages(const AveragedScores& a) {
  return {{"precision", a.precision}, {"recall", a.recall}, {"f1", a.f1}};
}

json Means(const ScoreMeans& m) {
  return {{"count", m.count},
          {"confidence", m.confidence},
          {"vagueness", m.vagueness},
          {"discrepancy", m.discrepancy},
          {"clarity", m.clarity}};
}

json ModeLabels() {
  json labels = json::array();
  for (Mode m : kAllModes) labels.push_back(std::string(ModeName(m)));
  return labels;
}

json OptionalMode(const std::optional<Mode>& m) {
  return m ? json(std::string(ModeName(*m))) : json(nullptr);
}

}  // namespace

json CommandTypesToJson(const ConditionSummary& s) {
  json by_type = json::object();
  for (int i = 0; i < kCommandTypeCount; ++i) {
    const auto& f = s.by_command_type[static_cast<std::size_t>(i)];
    // Undefined figures (no events of this type) are null, not 0.
    by_type[std::string(CommandTypeName(static_cast<CommandType>(i)))] = {
        {"support", f.support},
        {"f1", f.weighted ? json(f.weighted->f1) : json(nullptr)},
        {"precision", f.weighted ? json(f.weighted->precision) : json(nullptr)},
        {"recall", f.weighted ? json(f.weighted->recall) : json(nullptr)},
        {"accuracy", f.accuracy ? json(*f.accuracy) : json(nullptr)}};
  }
  return by_type;
}

json SummaryToJson(const ConditionSummary& s) {
  json j;
  j["condition"] = s.condition;
  j["events"] = s.events;
  j["errors"] = s.errors;
  j["evaluated"] = s.evaluated;
  j["accuracy"] = s.accuracy;
  j["weighted"] = Averages(s.weighted);
  j["macro"] = Averages(s.macro);
  j["brier"] = s.brier;
  j["ece"] = s.ece;
  j["by_command_type"] = CommandTypesToJson(s);
  json conf_by_type = json::object();
  for (int i = 0; i < kCommandTypeCount; ++i) {
    conf_by_type[std::string(CommandTypeName(static_cast<CommandType>(i)))] =
        s.by_command_type[static_cast<std::size_t>(i)].confusion;
  }
  json per_class = json::object();
  for (Mode m : kAllModes) {
    const auto& c = s.per_class[static_cast<std::size_t>(ModeIndex(m))];
    per_class[std::string(ModeName(m))] = {
        {"precision", c.precision}, {"recall", c.recall}, {"f1", c.f1}, {"support", c.support}};
  }
  j["per_class"] = per_class;
  j["refined"] = {{"count", s.refined.count},         {"correct", s.refined.correct},
                  {"incorrect", s.refined.incorrect}, {"initial_correct", s.refined.initial_correct},
                  {"fixed", s.refined.fixed},         {"broken", s.refined.broken}};
  j["guard_overrides"] = s.guard.overrides;
  j["guard"] = {{"overrides", s.guard.overrides}, {"fixed", s.guard.fixed}, {"broken", s.guard.broken}};
  j["confirmation"] = {{"flagged", s.confirmation.flagged},
                       {"wrong", s.confirmation.wrong},
                       {"wrong_flagged", s.confirmation.wrong_flagged},
                       {"wrong_confident", s.confirmation.wrong_confident}};
  if (s.cascade.events > 0) {
    const CascadeFigures& c = s.cascade;
    j["cascade"] = {{"events", c.events},
                    {"revised", c.revised},
                    {"agreed", c.agreed},
                    {"agreement_rate", c.revised > 0 ? static_cast<double>(c.agreed) / c.revised : 0.0},
                    {"changed_mode", c.changed_mode},
                    {"provisional_correct", c.provisional_correct},
                    {"final_correct", c.final_correct},
                    {"fixed", c.fixed},
                    {"broken", c.broken},
                    {"skips", c.skips}};
  }
  j["unsafe_transitions"] = s.unsafe_transitions;
  j["transitions_checked"] = s.transitions_checked;
  j["score_means"] = {{"correct", Means(s.means_correct)}, {"incorrect", Means(s.means_incorrect)}};
  j["confusion"] = {{"labels", ModeLabels()}, {"matrix", s.confusion}};
  j["confusion_by_command_type"] = conf_by_type;
  json lat = json::object();
  for (const auto& [stage, f] : s.latency_ms) {
    lat[stage] = {{"count", f.count}, {"mean", f.mean}, {"p50", f.p50},
                  {"p90", f.p90},     {"p99", f.p99},   {"max", f.max}};
  }
  j["latency_ms"] = lat;
  return j;
}

json ResultToJson(const EvalResult& r) {
  json j;
  j["schema_version"] = kSchemaVersion;
  j["tool"] = "locomem eval";
  const RunMetadata& m = r.meta;
  j["run"] = {{"dataset", m.dataset},
              {"dataset_events", m.dataset_events},
              {"calibrated_from", m.calibrated_from},
              {"calibration_events", m.calibration_events},
              {"backend", m.backend},
              {"target", m.target},
              {"guard_enabled", m.guard_enabled},
              {"conditions", m.conditions},
              {"interrupted", m.interrupted},
              {"started_at", m.started_at},
              {"duration_s", m.duration_s}};
  json conds = json::array();
  for (const auto& s : r.summaries) conds.push_back(SummaryToJson(s));
  j["conditions"] = conds;
  json cmp = json::array();
  for (const auto& c : r.refinements) {
    cmp.push_back({{"refined_in", c.refined_in},
                   {"count", c.count},
                   {"correct_by_condition", c.correct_by_condition},
                   {"present_by_condition", c.present_by_condition}});
  }
  j["refinement_comparison"] = cmp;
  if (r.folds) j["folds"] = FoldsToJson(*r.folds);
  return j;
}

json RecordToJson(const EvalRecord& r) {
  json stages = json::object();
  for (const auto& [stage, ms] : r.stage_ms) stages[stage] = ms;
  json j = {{"id", r.id},
            {"condition", r.condition},
            {"timestamp", r.timestamp},
            {"command", r.command},
            {"command_type", std::string(CommandTypeName(r.command_type))},
            {"true_mode", std::string(ModeName(r.true_mode))},
            {"previous_true_mode", OptionalMode(r.previous_true_mode)},
            {"predicted_mode", OptionalMode(r.predicted_mode)},
            {"initial_mode", OptionalMode(r.initial_mode)},
            {"correct", r.correct()},
            {"confidence", r.confidence},
            {"vagueness", r.vagueness},
            {"discrepancy", r.discrepancy},
            {"importance", r.importance},
            {"clarity", r.clarity},
            {"threshold", r.threshold},
            {"refined", r.refined},
            {"guard_override", r.guard_override},
            {"guard_original_mode", OptionalMode(r.guard_original_mode)},
            {"needs_confirmation", r.needs_confirmation},
            {"backend", r.backend},
            {"fallback_reason", r.fallback_reason},
            {"degraded", r.degraded},
            {"latency", {{"client_total_ms", r.latency_ms}, {"stages_ms", stages}}},
            {"error", r.error}};
  if (r.fold > 0) {
    j["fold"] = r.fold;
    j["run"] = r.run;
  }
  if (r.provisional_mode) {
    j["cascade"] = {{"provisional_mode", OptionalMode(r.provisional_mode)},
                    {"llm_revised", r.llm_revised},
                    {"llm_agreed", r.llm_agreed},
                    {"revision_changed_mode", r.revision_changed_mode},
                    {"llm_skip", r.llm_skip}};
  }
  return j;
}

Status WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Internal("cannot open " + tmp.string() + " for writing");
    out << text;
    if (!out) return Internal("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Internal("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  return Status::Ok();
}

Status WriteResultJson(const std::filesystem::path& path, const EvalResult& r) {
  return WriteTextFile(path, ResultToJson(r).dump(2) + "\n");
}

Status WritePredictionsJsonl(const std::filesystem::path& path, const std::vector<EvalRecord>& records) {
  std::string text;
  for (const auto& r : records) text += RecordToJson(r).dump() + "\n";
  return WriteTextFile(path, text);
}

}  // namespace locomem::eval
