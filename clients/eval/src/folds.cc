#include "locomem/eval/folds.h"

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <system_error>

#include "locomem/eval/json_output.h"

namespace locomem::eval {
namespace fs = std::filesystem;

std::string_view FoldsModeName(FoldsMode m) {
  return m == FoldsMode::kForward ? "forward" : "others";
}

std::optional<FoldsMode> FoldsModeFromName(std::string_view name) {
  if (name == "others") return FoldsMode::kOthers;
  if (name == "forward") return FoldsMode::kForward;
  return std::nullopt;
}

bool ConditionReadsLtm(std::string_view condition) {
  return condition == "stm+ltm";
}

std::vector<int> FoldPlan::CalibrationBlocks(int b) const {
  std::vector<int> out;
  const int last = mode == FoldsMode::kForward ? b : k;
  for (int i = 0; i < last; ++i)
    if (i != b) out.push_back(i);
  return out;
}

Result<FoldPlan> PlanFolds(std::size_t events, int k, FoldsMode mode) {
  if (k < 2) return InvalidArgument("--folds must be at least 2 (got " + std::to_string(k) + ")");
  if (static_cast<std::size_t>(k) > events) {
    return InvalidArgument("--folds " + std::to_string(k) + " is more than the " + std::to_string(events) +
                           " events of the recording");
  }
  FoldPlan plan;
  plan.k = k;
  plan.mode = mode;
  const auto n = events;
  const auto kk = static_cast<std::size_t>(k);
  for (std::size_t b = 0; b < kk; ++b) plan.blocks.push_back({b * n / kk, (b + 1) * n / kk});
  return plan;
}

Dataset SubsetDataset(const Dataset& ds, const std::vector<FoldBlock>& blocks) {
  Dataset out;
  out.dir = ds.dir;
  out.index = ds.index;
  for (const FoldBlock& b : blocks)
    for (std::size_t i = b.begin; i < b.end && i < ds.events.size(); ++i) out.events.push_back(ds.events[i]);
  return out;
}

Status WriteDatasetSubset(const Dataset& ds, const std::vector<FoldBlock>& blocks, const fs::path& dir) {
  // The entries are copied as they are in the source file, so the subset is
  // read exactly as the source would be (same strings, same fields).
  const fs::path source = ds.index;
  LOCOMEM_ASSIGN_OR_RETURN(std::string text, ReadFileBytes(source));
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_array()) return InvalidArgument(source.string() + " must hold a JSON array of events");
  std::map<std::string, const nlohmann::json*> by_id;
  for (const auto& o : doc)
    if (o.is_object() && o.contains("id") && o["id"].is_string()) by_id[o["id"].get<std::string>()] = &o;
  std::error_code ec;
  fs::create_directories(dir / "images", ec);
  if (ec) return Internal("cannot create " + (dir / "images").string() + ": " + ec.message());
  nlohmann::json out = nlohmann::json::array();
  for (const DatasetEvent& e : SubsetDataset(ds, blocks).events) {
    const auto it = by_id.find(e.id);
    if (it == by_id.end()) return NotFound("event " + e.id + " is not in " + source.string());
    out.push_back(*it->second);
    const fs::path image = dir / "images" / (e.id + ".jpg");
    fs::remove(image, ec);
    fs::create_symlink(fs::absolute(e.image_path), image, ec);
    if (ec) {
      fs::copy_file(e.image_path, image, fs::copy_options::overwrite_existing, ec);
      if (ec)
        return Internal("cannot copy " + e.image_path.string() + " to " + image.string() + ": " +
                        ec.message());
    }
  }
  return WriteTextFile(dir / "data.json", out.dump(2) + "\n");
}

namespace {

// Replays one fold run and appends its records, tagged with fold and run.
Status RunOne(const Dataset& block, const FoldsRunOptions& options, const PredictorFactory& make_predictor,
              const FoldRunSpec& spec, std::vector<std::string> conditions, FoldsRunOutput& out) {
  const std::string what = "fold " + std::to_string(spec.fold) + " " + spec.run;
  const auto t0 = std::chrono::steady_clock::now();
  auto predictor = make_predictor(spec);
  if (!predictor.ok()) return predictor.status().WithContext(what);
  RunOptions ro;
  ro.conditions = conditions;
  ro.label = "fold " + std::to_string(spec.fold) + "/" + std::to_string(options.plan.k) + " " + spec.run;
  ro.stop = options.stop;
  ro.on_progress = options.on_progress;
  ro.max_leading_failures = options.max_leading_failures;
  auto run = RunEval(block, **predictor, ro);
  FoldRunInfo info;
  info.fold = spec.fold;
  info.run = spec.run;
  info.conditions = std::move(conditions);
  info.calibration_events = (*predictor)->calibration_events();
  predictor->reset();  // ends the sessions, removes the run's databases
  info.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!run.ok()) return run.status().WithContext(what);
  for (EvalRecord& r : run->records) {
    r.fold = spec.fold;
    r.run = spec.run;
    out.records.push_back(std::move(r));
  }
  if (!spec.calibrate_dir.empty()) {
    for (int b : options.plan.CalibrationBlocks(spec.fold - 1)) info.calibration_blocks.push_back(b + 1);
  }
  out.runs.push_back(std::move(info));
  if (run->interrupted) out.interrupted = true;
  return Status::Ok();
}

}  // namespace

Result<FoldsRunOutput> RunFolds(const Dataset& dataset, const FoldsRunOptions& options,
                                const PredictorFactory& make_predictor) {
  FoldsRunOutput out;
  const FoldPlan& plan = options.plan;
  std::vector<std::string> calibrated_conditions;
  for (const std::string& c : options.conditions)
    if (ConditionReadsLtm(c)) calibrated_conditions.push_back(c);
  const auto stopped = [&] { return options.stop && options.stop->load(std::memory_order_relaxed); };
  for (int b = 0; b < plan.k && !out.interrupted; ++b) {
    if (stopped()) {
      out.interrupted = true;
      break;
    }
    const Dataset block = SubsetDataset(dataset, {plan.blocks[static_cast<std::size_t>(b)]});
    FoldRunSpec cold;
    cold.fold = b + 1;
    cold.run = std::string(kColdRun);
    LOCOMEM_RETURN_IF_ERROR(RunOne(block, options, make_predictor, cold, options.conditions, out));
    const std::vector<int> calibration = plan.CalibrationBlocks(b);
    if (out.interrupted || calibrated_conditions.empty() || calibration.empty()) continue;
    if (stopped()) {
      out.interrupted = true;
      break;
    }
    std::vector<FoldBlock> cal_blocks;
    for (int c : calibration) cal_blocks.push_back(plan.blocks[static_cast<std::size_t>(c)]);
    FoldRunSpec calibrated;
    calibrated.fold = b + 1;
    calibrated.run = std::string(kCalibratedRun);
    calibrated.calibrate_dir = options.work_dir / ("fold-" + std::to_string(b + 1) + "-calibration");
    LOCOMEM_RETURN_IF_ERROR(
        WriteDatasetSubset(dataset, cal_blocks, calibrated.calibrate_dir)
            .WithContext("writing the calibration blocks of fold " + std::to_string(b + 1)));
    const Status st = RunOne(block, options, make_predictor, calibrated, calibrated_conditions, out);
    if (!options.keep_calibration_dirs) {
      std::error_code ec;
      fs::remove_all(calibrated.calibrate_dir, ec);
    }
    LOCOMEM_RETURN_IF_ERROR(st);
  }
  return out;
}

}  // namespace locomem::eval
