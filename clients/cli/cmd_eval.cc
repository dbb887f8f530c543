// `locomem eval`: replay a labelled recording, measure, report.
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "commands.h"
#include "locomem/agent/agent_config.h"
#include "locomem/eval/inprocess_predictor.h"
#include "locomem/eval/interrupt.h"
#include "locomem/eval/json_output.h"
#include "locomem/eval/paper.h"
#include "locomem/eval/remote_predictor.h"
#include "locomem/eval/report.h"
#include "locomem/eval/runner.h"

namespace locomem::cli {
namespace {

struct EvalArgs {
  std::string data;
  std::string calibrate;
  std::string conditions = "nomem,stm,stm+ltm";
  std::string backend = "local";
  bool no_guard = false;
  std::string target;
  std::string token;
  std::string config;
  std::string json;
  std::string predictions;
  std::string report;
  std::string work_dir;
  bool quiet = false;
};

Result<std::vector<std::string>> ParseConditions(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::string c;
    for (char ch : item)
      if (ch != ' ') c += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (c == "stmonly" || c == "stm_only") c = "stm";
    if (c == "stm_ltm" || c == "stmltm") c = "stm+ltm";
    if (c != "nomem" && c != "stm" && c != "stm+ltm") {
      return InvalidArgument("unknown condition '" + item + "' (use nomem, stm, stm+ltm)");
    }
    for (const auto& seen : out)
      if (seen == c) return InvalidArgument("condition '" + c + "' given twice");
    out.push_back(c);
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

std::string RunId() {
  std::random_device rd;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", rd());
  return buf;
}

Result<agent::AgentConfig> LoadAgentConfig(const EvalArgs& a) {
  agent::AgentConfig cfg;
  if (!a.config.empty()) {
    std::ifstream in(a.config);
    if (!in) return NotFound("cannot open --config " + a.config);
    std::stringstream ss;
    ss << in.rdbuf();
    LOCOMEM_ASSIGN_OR_RETURN(cfg, agent::ParseAgentConfig(ss.str()));
  }
  agent::ApplyEnvOverrides(cfg);
  cfg.backend = a.backend;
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

int RunEvalCommand(const EvalArgs& a) {
  // First, before any thread exists, so every thread inherits the mask.
  eval::InterruptWatcher interrupt;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "locomem eval: %s\n", s.ToString().c_str());
    return 1;
  };
  auto conditions = ParseConditions(a.conditions);
  if (!conditions.ok()) return fail(conditions.status());
  auto dataset = eval::LoadDataset(a.data);
  if (!dataset.ok()) return fail(dataset.status());
  if (dataset->events.empty()) return fail(InvalidArgument(a.data + "/data.json holds no events"));
  auto agent_cfg = LoadAgentConfig(a);
  if (!agent_cfg.ok()) return fail(agent_cfg.status());
  auto guard = agent::MakeSafetyGuard(*agent_cfg);
  if (!guard.ok()) return fail(guard.status());

  eval::EvalResult result;
  result.meta.dataset = a.data;
  result.meta.dataset_events = static_cast<int>(dataset->events.size());
  result.meta.calibrated_from = a.calibrate;
  result.meta.backend = a.backend;
  result.meta.target = a.target;
  result.meta.guard_enabled = !a.no_guard;
  result.meta.conditions = *conditions;
  result.meta.started_at = UtcNow();
  const auto t0 = std::chrono::steady_clock::now();

  std::unique_ptr<eval::EventPredictor> predictor;
  std::function<int()> calibration_events;
  std::filesystem::path work_dir;
  if (!a.target.empty()) {
    eval::RemoteConfig rc;
    rc.target = a.target;
    rc.backend = a.backend;
    rc.guard_enabled = !a.no_guard;
    rc.calibrate_dir = a.calibrate;
    rc.run_id = RunId();
    rc.bearer_token = a.token;
    if (rc.bearer_token.empty()) {
      if (const char* env = std::getenv("LOCOMEM_API_TOKEN")) rc.bearer_token = env;
    }
    auto remote = eval::RemotePredictor::Create(rc);
    if (!remote.ok()) return fail(remote.status());
    auto* raw = remote->get();
    calibration_events = [raw] { return raw->calibration_events(); };
    predictor = std::move(remote).value();
  } else {
    work_dir = a.work_dir.empty() ? std::filesystem::temp_directory_path() / ("locomem-eval-" + RunId())
                                  : std::filesystem::path(a.work_dir);
    eval::InProcessConfig ic;
    ic.agent = *agent_cfg;
    ic.guard_enabled = !a.no_guard;
    ic.calibrate_dir = a.calibrate;
    ic.work_dir = work_dir;
    auto local = eval::InProcessPredictor::Create(ic);
    if (!local.ok()) return fail(local.status());
    auto* raw = local->get();
    calibration_events = [raw] { return raw->calibration_events(); };
    predictor = std::move(local).value();
  }

  const bool tty = isatty(STDERR_FILENO) != 0;
  eval::RunOptions ro;
  ro.conditions = *conditions;
  ro.stop = &interrupt.stop();
  int last_decile = -1;
  int max_calibration = 0;
  ro.on_progress = [&](const eval::Progress& p) {
    max_calibration = std::max(max_calibration, calibration_events());
    if (a.quiet) return;
    if (tty) {
      std::fprintf(stderr, "\r%s", eval::FormatProgress(p).c_str());
      if (p.done == p.total) std::fputc('\n', stderr);
    } else {
      // Not a terminal (CI logs): one line per 10 %.
      const int decile = p.total > 0 ? p.done * 10 / p.total : 10;
      if (decile != last_decile || p.done == p.total) {
        std::fprintf(stderr, "%s\n", eval::FormatProgress(p).c_str());
        last_decile = decile;
      }
    }
  };
  auto run = eval::RunEval(*dataset, *predictor, ro);
  predictor.reset();  // ends sessions, removes the temp databases
  if (!work_dir.empty() && a.work_dir.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(work_dir, ec);
  }
  if (!run.ok()) return fail(run.status());
  result.records = std::move(run->records);
  result.meta.interrupted = run->interrupted;
  result.meta.calibration_events = max_calibration;
  result.meta.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const agent::SafetyGuard& g = *guard;
  eval::ComputeFigures(result, [&g](Mode from, Mode to) { return g.Allowed(from, to); });

  int rc = 0;
  if (!a.json.empty()) {
    const Status s = eval::WriteResultJson(a.json, result);
    if (!s.ok()) rc = fail(s);
  }
  if (!a.predictions.empty()) {
    const Status s = eval::WritePredictionsJsonl(a.predictions, result.records);
    if (!s.ok()) rc = fail(s);
  }
  if (!a.report.empty()) {
    const Status s = eval::WriteReport(a.report, result);
    if (!s.ok()) rc = fail(s);
  }
  PrintSummary(result);
  if (run->interrupted) {
    std::fprintf(stderr, "locomem eval: interrupted; figures cover the %zu predictions made\n",
                 result.records.size());
    return 130;
  }
  return rc;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "replay a labelled recording and measure (method.md ablation)");
  cmd->add_option("--data", args->data, "dataset directory (data.json + images/)")->required();
  cmd->add_option("--calibrate", args->calibrate,
                  "labelled walk imported into LTM as confirmed events first");
  cmd->add_option("--conditions", args->conditions, "comma list of nomem, stm, stm+ltm (default: all three)");
  cmd->add_option("--backend", args->backend, "local | openai | cascade (default local)");
  cmd->add_flag("--no-guard", args->no_guard, "disable the safety guard (ablation)");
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
  cmd->callback([args, &exit_code] { exit_code = RunEvalCommand(*args); });
}

}  // namespace locomem::cli
