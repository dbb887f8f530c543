// `locomem eval --folds K`: time-ordered cross-validation (docs/EVALUATION.md).
#include <chrono>
#include <cstdio>

#include "cmd_eval.h"
#include "locomem/eval/fold_figures.h"
#include "locomem/eval/folds.h"

namespace locomem::cli {

int RunEvalFolds(const EvalContext& ctx, eval::EvalResult& result) {
  const EvalArgs& a = ctx.args;
  const auto t0 = std::chrono::steady_clock::now();
  const auto mode = eval::FoldsModeFromName(a.folds_mode);
  auto plan =
      eval::PlanFolds(ctx.dataset.events.size(), FoldCount(a), mode.value_or(eval::FoldsMode::kOthers));
  if (!plan.ok()) return ReportFailure(plan.status());
  const std::filesystem::path work_dir = EvalWorkDir(a);
  const std::string run_id = RunId();

  eval::FoldsRunOptions fo;
  fo.plan = *plan;
  fo.conditions = ctx.conditions;
  fo.work_dir = work_dir;
  fo.keep_calibration_dirs = !a.work_dir.empty();
  fo.stop = &ctx.interrupt.requested();
  fo.on_progress = MakeProgressPrinter(a.quiet);
  // Every fold run gets its own predictor: its own SQLite files in-process,
  // its own sessions and LTM namespaces on a service.
  const eval::PredictorFactory factory = [&](const eval::FoldRunSpec& spec) {
    const std::string name = "fold-" + std::to_string(spec.fold) + "-" + spec.run;
    return MakeEvalPredictor(ctx, spec.calibrate_dir.string(), run_id + "-" + name, work_dir / name);
  };
  auto run = eval::RunFolds(ctx.dataset, fo, factory);
  RemoveTempWorkDir(a, work_dir);
  if (!run.ok()) return ReportFailure(run.status());

  result.meta.interrupted = run->interrupted;
  result.meta.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const agent::SafetyGuard& g = ctx.guard;
  result.folds = eval::SummarizeFolds(ctx.dataset, *plan, ctx.conditions, *run,
                                      [&g](Mode from, Mode to) { return g.Allowed(from, to); });
  result.records = std::move(run->records);

  const int rc = WriteEvalOutputs(a, result);
  std::fputs(eval::FormatFoldsTable(*result.folds).c_str(), stdout);
  std::printf("duration %.1f s\n", result.meta.duration_s);
  if (result.meta.interrupted) {
    std::fprintf(stderr, "locomem eval: interrupted; figures cover the %zu predictions made\n",
                 result.records.size());
    return 130;
  }
  return rc;
}

}  // namespace locomem::cli
