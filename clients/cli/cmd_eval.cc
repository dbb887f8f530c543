// `locomem eval`: replay a labelled recording, measure, report.
#include "cmd_eval.h"

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "agent_config_file.h"
#include "commands.h"
#include "locomem/agent/agent_factory.h"
#include "locomem/agent/backend_kind.h"
#include "locomem/condition.h"
#include "locomem/eval/folds.h"
#include "locomem/eval/inprocess_predictor.h"
#include "locomem/eval/json_output.h"
#include "locomem/eval/paper.h"
#include "locomem/eval/remote_predictor.h"
#include "locomem/eval/report.h"

namespace locomem::cli {
namespace {

// The comma list of --conditions, each read by the one condition name table
// (locomem/condition.h) and kept under its canonical name, which the
// predictors, reports and JSON output use.
Result<std::vector<std::string>> ParseConditions(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    LOCOMEM_ASSIGN_OR_RETURN(const Condition c, ParseCondition(item, "--conditions"));
    const std::string name(ConditionName(c));
    for (const auto& seen : out)
      if (seen == name) return InvalidArgument("condition '" + name + "' given twice");
    out.push_back(name);
  }
  if (out.empty()) return InvalidArgument("--conditions is empty");
  return out;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Result<agent::AgentConfig> LoadAgentConfig(const EvalArgs& a, const config::Environment& env) {
  LOCOMEM_ASSIGN_OR_RETURN(agent::AgentConfig cfg, LoadAgentConfigFile(a.config, env));
  LOCOMEM_ASSIGN_OR_RETURN(cfg.backend, agent::ParseBackendKind(a.backend, "--backend"));
  return cfg;
}

void PrintSummary(const eval::EvalResult& r) {
  std::printf("%-8s %5s %6s %6s %6s %6s %6s %6s %7s %7s %6s\n", "cond", "n", "acc", "P", "R", "F1", "Brier",
              "ECE", "refined", "guard", "unsafe");
  for (const auto& s : r.summaries) {
    std::printf("%-8s %5d %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %7d %7d %6d\n",
                std::string(eval::ConditionDisplayName(s.condition)).c_str(), s.evaluated, s.accuracy,
                s.weighted.precision, s.weighted.recall, s.weighted.f1, s.brier, s.ece, s.refined.count,
                s.guard.overrides, s.unsafe_transitions);
  }
  for (const auto& s : r.summaries) {
    const eval::ConfirmationFigures& c = s.confirmation;
    std::printf("%-8s confirmation: %d answers flagged; of %d wrong, %d flagged and %d given with p >= 0.9\n",
                std::string(eval::ConditionDisplayName(s.condition)).c_str(), c.flagged, c.wrong,
                c.wrong_flagged, c.wrong_confident);
  }
  for (const auto& s : r.summaries) {
    const eval::CascadeFigures& c = s.cascade;
    if (c.events == 0) continue;
    std::string skips;
    for (const auto& [reason, n] : c.skips) skips += " " + reason + "=" + std::to_string(n);
    std::printf(
        "%-8s cascade: revised %d/%d, agreement %.3f (%d/%d), mode changed %d, provisional correct %d, "
        "final correct %d, fixed %d, broken %d, skipped:%s\n",
        std::string(eval::ConditionDisplayName(s.condition)).c_str(), c.revised, c.events,
        c.revised > 0 ? static_cast<double>(c.agreed) / c.revised : 0.0, c.agreed, c.revised, c.changed_mode,
        c.provisional_correct, c.final_correct, c.fixed, c.broken, skips.empty() ? " none" : skips.c_str());
  }
  for (const auto& s : r.summaries) {
    std::printf("%-8s F1 by type:", std::string(eval::ConditionDisplayName(s.condition)).c_str());
    for (int i = 0; i < eval::kCommandTypeCount; ++i) {
      const auto& f = s.by_command_type[static_cast<std::size_t>(i)];
      if (f.weighted) {
        std::printf(" %s %.3f (n=%d)",
                    std::string(eval::CommandTypeName(static_cast<eval::CommandType>(i))).c_str(),
                    f.weighted->f1, f.support);
      }
    }
    std::printf("\n");
  }
}

std::optional<int> ParseWholeNumber(const std::string& text) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

// Flag values and combinations that cannot work: reported with exit status 2
// before anything runs (K > events is checked once the dataset is loaded).
std::optional<std::string> FoldsUsageError(const EvalArgs& a) {
  if (!a.folds_given) {
    if (a.folds_mode_given) return "--folds-mode needs --folds K";
    return std::nullopt;
  }
  const std::optional<int> k = ParseWholeNumber(a.folds);
  if (!k) return "--folds must be a whole number of blocks (got '" + a.folds + "')";
  if (*k < 2) return "--folds must be at least 2 (got " + a.folds + ")";
  if (!eval::FoldsModeFromName(a.folds_mode))
    return "--folds-mode must be 'others' or 'forward' (got '" + a.folds_mode + "')";
  if (!a.calibrate.empty()) {
    return "--folds and --calibrate cannot be combined: with --folds the calibration of each fold is the "
           "recording's other blocks";
  }
  if (!a.report.empty()) return "--report is not available with --folds (use --json and --predictions)";
  return std::nullopt;
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "locomem eval: %s\n", message.c_str());
  return kUsageError;
}

int RunSingle(const EvalContext& ctx, eval::EvalResult& result) {
  const EvalArgs& a = ctx.args;
  const auto t0 = std::chrono::steady_clock::now();
  const std::filesystem::path work_dir = EvalWorkDir(a);
  auto predictor = MakeEvalPredictor(ctx, a.calibrate, RunId(), work_dir);
  if (!predictor.ok()) return ReportFailure(predictor.status());

  eval::RunOptions ro;
  ro.conditions = ctx.conditions;
  ro.stop = &ctx.interrupt.requested();
  int max_calibration = 0;
  // The count is read while the run goes: it is reset when the next
  // condition begins.
  const eval::EventPredictor* p = predictor->get();
  ro.on_progress = [&, print = MakeProgressPrinter(a.quiet)](const eval::Progress& progress) {
    max_calibration = std::max(max_calibration, p->calibration_events());
    print(progress);
  };
  auto run = eval::RunEval(ctx.dataset, **predictor, ro);
  predictor->reset();  // ends sessions, removes the temp databases
  RemoveTempWorkDir(a, work_dir);
  if (!run.ok()) return ReportFailure(run.status());
  result.records = std::move(run->records);
  result.meta.interrupted = run->interrupted;
  result.meta.calibration_events = max_calibration;
  result.meta.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const agent::SafetyGuard& g = ctx.guard;
  eval::ComputeFigures(result, [&g](Mode from, Mode to) { return g.Allowed(from, to); });

  const int rc = WriteEvalOutputs(a, result);
  PrintSummary(result);
  if (run->interrupted) {
    std::fprintf(stderr, "locomem eval: interrupted; figures cover the %zu predictions made\n",
                 result.records.size());
    return 130;
  }
  return rc;
}

// Ctrl-C during a replay: the first stops after the current event (the
// figures then cover the predictions made), the second ends at once.
void OnReplayInterrupt(int /*signo*/, int count) {
  if (count > 1) {
    std::fputs("\nlocomem: interrupted twice, exiting now\n", stderr);
    std::_Exit(130);
  }
  std::fputs("\nlocomem: stopping after the current event (Ctrl-C again to quit at once)\n", stderr);
}

int RunEvalCommand(const EvalArgs& a, const config::Environment& env) {
  // First, before any thread exists, so every thread inherits the mask.
  SignalWatcher interrupt(OnReplayInterrupt);
  if (const auto usage = FoldsUsageError(a)) return UsageError(*usage);
  auto conditions = ParseConditions(a.conditions);
  if (!conditions.ok()) return ReportFailure(conditions.status());
  auto dataset = eval::LoadDataset(a.data);
  if (!dataset.ok()) return ReportFailure(dataset.status());
  if (!a.audio_dir.empty()) {
    if (const Status s = eval::AttachAudio(*dataset, a.audio_dir); !s.ok()) return ReportFailure(s);
  }
  if (dataset->events.empty()) return ReportFailure(InvalidArgument(a.data + "/data.json holds no events"));
  if (a.folds_given && static_cast<std::size_t>(FoldCount(a)) > dataset->events.size()) {
    return UsageError("--folds " + a.folds + " is more than the " + std::to_string(dataset->events.size()) +
                      " events of " + a.data);
  }
  auto agent_cfg = LoadAgentConfig(a, env);
  if (!agent_cfg.ok()) return ReportFailure(agent_cfg.status());
  auto guard = agent::MakeSafetyGuard(*agent_cfg);
  if (!guard.ok()) return ReportFailure(guard.status());

  eval::EvalResult result;
  result.meta.dataset = a.data;
  result.meta.dataset_events = static_cast<int>(dataset->events.size());
  result.meta.calibrated_from = a.calibrate;
  result.meta.backend = a.backend;
  result.meta.target = a.target;
  result.meta.guard_enabled = !a.no_guard;
  result.meta.conditions = *conditions;
  result.meta.started_at = UtcNow();
  const EvalContext ctx{a, interrupt, *dataset, *agent_cfg, *guard, *conditions};
  return a.folds_given ? RunEvalFolds(ctx, result) : RunSingle(ctx, result);
}

}  // namespace

int FoldCount(const EvalArgs& a) {
  return a.folds_given ? ParseWholeNumber(a.folds).value_or(0) : 0;
}

std::filesystem::path EvalWorkDir(const EvalArgs& a) {
  return a.work_dir.empty() ? std::filesystem::temp_directory_path() / ("locomem-eval-" + RunId())
                            : std::filesystem::path(a.work_dir);
}

void RemoveTempWorkDir(const EvalArgs& a, const std::filesystem::path& work_dir) {
  if (!a.work_dir.empty()) return;  // the user's --work-dir is kept
  std::error_code ec;
  std::filesystem::remove_all(work_dir, ec);
}

int ReportFailure(const Status& s) {
  std::fprintf(stderr, "locomem eval: %s\n", s.ToString().c_str());
  return 1;
}

std::string RunId() {
  std::random_device rd;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", rd());
  return buf;
}

Result<std::unique_ptr<eval::EventPredictor>> MakeEvalPredictor(const EvalContext& ctx,
                                                                const std::string& calibrate_dir,
                                                                const std::string& run_id,
                                                                const std::filesystem::path& work_dir) {
  const EvalArgs& a = ctx.args;
  if (!a.target.empty()) {
    eval::RemoteConfig rc;
    rc.target = a.target;
    rc.backend = a.backend;
    rc.guard_enabled = !a.no_guard;
    rc.calibrate_dir = calibrate_dir;
    rc.run_id = run_id;
    rc.bearer_token = a.token;  // --token, else LOCOMEM_API_TOKEN (set by AddEvalCommand)
    LOCOMEM_ASSIGN_OR_RETURN(auto remote, eval::RemotePredictor::Create(rc));
    return std::unique_ptr<eval::EventPredictor>(std::move(remote));
  }
  eval::InProcessConfig ic;
  ic.agent = ctx.agent;
  ic.guard_enabled = !a.no_guard;
  ic.fit_site_model = !a.no_site_model;
  ic.calibrate_dir = calibrate_dir;
  ic.work_dir = work_dir;
  LOCOMEM_ASSIGN_OR_RETURN(auto local, eval::InProcessPredictor::Create(ic));
  return std::unique_ptr<eval::EventPredictor>(std::move(local));
}

std::function<void(const eval::Progress&)> MakeProgressPrinter(bool quiet) {
  if (quiet) return [](const eval::Progress&) {};
  const bool tty = isatty(STDERR_FILENO) != 0;
  return [tty, last_decile = -1](const eval::Progress& p) mutable {
    if (tty) {
      std::fprintf(stderr, "\r%s", eval::FormatProgress(p).c_str());
      if (p.done == p.total) std::fputc('\n', stderr);
      return;
    }
    // Not a terminal (CI logs): one line per 10 %.
    const int decile = p.total > 0 ? p.done * 10 / p.total : 10;
    if (decile != last_decile || p.done == p.total) {
      std::fprintf(stderr, "%s\n", eval::FormatProgress(p).c_str());
      last_decile = decile;
    }
  };
}

int WriteEvalOutputs(const EvalArgs& a, const eval::EvalResult& result) {
  int rc = 0;
  if (!a.json.empty()) {
    const Status s = eval::WriteResultJson(a.json, result);
    if (!s.ok()) rc = ReportFailure(s);
  }
  if (!a.predictions.empty()) {
    const Status s = eval::WritePredictionsJsonl(a.predictions, result.records);
    if (!s.ok()) rc = ReportFailure(s);
  }
  if (!a.report.empty()) {
    const Status s = eval::WriteReport(a.report, result);
    if (!s.ok()) rc = ReportFailure(s);
  }
  return rc;
}

void AddEvalCommand(CLI::App& app, int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "replay a labelled recording and measure (the memory ablation of docs/METHOD.md)");
  cmd->add_option("--data", args->data,
                  "recording directory (data.json + images/, or a clone of the reference repository)")
      ->required();
  cmd->add_option("--calibrate", args->calibrate,
                  "labelled walk imported into LTM as confirmed events first");
  cmd->add_option("--audio-dir", args->audio_dir,
                  "evaluate from speech: DIR/<event id>.wav|.opus|.ogg replaces each event's command text");
  cmd->add_option("--conditions", args->conditions,
                  "comma list of " + AcceptedConditionNames() + " (default: all three)");
  cmd->add_option("--backend", args->backend, "local | openai | cascade (default local)");
  cmd->add_flag("--no-guard", args->no_guard, "disable the safety guard (ablation)");
  cmd->add_flag(
      "--no-site-model", args->no_site_model,
      "calibration (--calibrate, the calibrated runs of --folds) imports the walk but fits no fusion "
      "model, as calibration against a service (--target) does; in-process only");
  cmd->add_option("--target", args->target,
                  "HOST:PORT of a running locomem-prediction (default: in-process)");
  cmd->add_option("--token", args->token, "API token for --target (env LOCOMEM_API_TOKEN)");
  cmd->add_option("--config", args->config, "agent YAML (the mapping under a service's `agent:` key)");
  cmd->add_option("--json", args->json, "write every figure as JSON (docs/EVALUATION.md)");
  cmd->add_option("--predictions", args->predictions, "write one JSON line per event and condition");
  cmd->add_option("--report", args->report, "write report.html + summary.md into this directory");
  cmd->add_option("--work-dir", args->work_dir,
                  "keep the per-condition SQLite files here (default: temp, removed)");
  cmd->add_flag("--quiet", args->quiet, "no progress bar");
  CLI::Option* folds = cmd->add_option(
      "--folds", args->folds,
      "time-ordered cross-validation: cut the recording into K blocks of consecutive events (K >= 2); "
      "replay each block cold (fresh memory, every condition) and calibrated (STM+LTM with the other "
      "blocks in LTM as confirmed events); report per fold, mean ± sd and pooled");
  folds->type_name("K");
  CLI::Option* folds_mode = cmd->add_option(
      "--folds-mode", args->folds_mode,
      "which blocks calibrate a fold: 'others' (the K-1 others, default) or 'forward' (only the blocks "
      "before it; block 1 has no calibrated run)");
  folds_mode->type_name("MODE");
  cmd->footer(
      "With --folds, NoMem and STMOnly never read LTM: their calibrated figures equal the cold ones and "
      "are not re-run. --folds cannot be combined with --calibrate or --report. See docs/EVALUATION.md.");
  cmd->callback([args, &exit_code, &env, folds, folds_mode] {
    args->folds_given = folds->count() > 0;
    args->folds_mode_given = folds_mode->count() > 0;
    if (args->token.empty()) args->token = env.NonEmpty("LOCOMEM_API_TOKEN");
    exit_code = RunEvalCommand(*args, env);
  });
}

}  // namespace locomem::cli
