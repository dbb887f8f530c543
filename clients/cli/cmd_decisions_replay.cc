// `locomem decisions --db ltm.db replay [EVENT_ID] [--session S] [--from T] [--to T]
//                                       [--config FILE] [--tolerance P]`
// runs stored decisions again from their kept inputs and replay context
// (agent::Agent::Replay) and prints what differs. Under the configuration
// each record names (stored in the database by the service that answered)
// by default; `--config FILE` replays under another one (a what-if).
//
// Exit codes: 0 every replayed decision gave the same answer; 1 an error
// (its code name and message on stderr); 2 bad usage; 4 at least one
// replay differs (each difference on stdout), or a named event cannot be
// replayed.
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "agent_config_file.h"
#include "commands.h"
#include "locomem/agent/agent.h"
#include "locomem/agent/local/fusion_model.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/decision_log.h"

namespace locomem::cli {
namespace {

constexpr int kUsage = 2;
constexpr int kDiffers = 4;
constexpr int kPageSize = 500;

struct ReplayFlags {
  std::string event_id;
  std::optional<std::string> session;
  std::optional<double> from;
  std::optional<double> to;
  std::string config;  ///< empty: each record's own
  double tolerance = 1e-6;
};

int Fail(const Status& s) {
  std::fprintf(stderr, "locomem decisions replay: %s\n", s.ToString().c_str());
  return 1;
}

/// Builds one agent per configuration and parses one model per id.
class Replayer {
 public:
  Replayer(memory::DecisionLog& log, const ReplayFlags& flags) : log_(log), flags_(flags) {}

  /// Replays one record with its kept inputs; prints one line (and its
  /// differences). Returns whether it gave the same answer; errors say why
  /// it could not run.
  Result<bool> Replay(const memory::DecisionRecord& record, const memory::DecisionInputs& inputs) {
    LOCOMEM_ASSIGN_OR_RETURN(agent::Agent * a, AgentFor(record));
    agent::ReplayOptions options;
    options.tolerance = flags_.tolerance;
    LOCOMEM_ASSIGN_OR_RETURN(options.site_model, ModelFor(record, *a));
    LOCOMEM_ASSIGN_OR_RETURN(agent::ReplayOutcome out, a->Replay(record, inputs, options));
    const bool same = out.differences.empty();
    std::printf("%s %s %s -> %s p %.9g, largest probability difference %.3g\n", same ? "SAME" : "DIFFERS",
                record.event_id.c_str(), std::string(ModeAbbreviation(record.final_mode)).c_str(),
                std::string(ModeAbbreviation(out.replayed.final_mode)).c_str(),
                out.replayed.final_probability, out.max_probability_difference);
    for (const auto& d : out.differences) std::printf("  %s\n", d.c_str());
    return same;
  }

 private:
  Result<agent::Agent*> AgentFor(const memory::DecisionRecord& record) {
    const std::string key = flags_.config.empty() ? record.config_hash : std::string("--config");
    if (auto it = agents_.find(key); it != agents_.end()) return it->second.get();
    agent::AgentConfig cfg;
    if (flags_.config.empty()) {
      auto text = log_.Config(record.config_hash);
      if (!text.ok())
        return FailedPrecondition("the configuration record " + record.event_id + " names (" +
                                  record.config_hash + ") is not stored; replay it with --config FILE");
      // The effective configuration as the service ran it: no environment on top.
      LOCOMEM_ASSIGN_OR_RETURN(cfg, LoadAgentConfigText(*text, "stored configuration " + record.config_hash));
    } else {
      LOCOMEM_ASSIGN_OR_RETURN(cfg, LoadAgentConfigFile(flags_.config, config::Environment::FromProcess()));
    }
    // Only the pipeline of the record's backend runs; nothing reads memory.
    cfg.backend = agent::BackendKind::kLocal;
    LOCOMEM_ASSIGN_OR_RETURN(auto built, agent::Agent::Create(cfg));
    agent::Agent* raw = built.get();
    agents_.emplace(key, std::move(built));
    return raw;
  }

  /// The site model the record was answered with; null for the cold model.
  Result<std::shared_ptr<const agent::local::FusionModel>> ModelFor(const memory::DecisionRecord& record,
                                                                    const agent::Agent& a) {
    const std::string key = record.ns + "\n" + record.calibration_model_id;
    if (auto it = models_.find(key); it != models_.end()) return it->second;
    std::shared_ptr<const agent::local::FusionModel> model;
    auto stored = log_.Model(record.ns, record.calibration_model_id);
    if (stored.ok()) {
      auto parsed = agent::local::FusionModel::FromJson(stored->body);
      if (!parsed.ok()) return parsed.status().WithContext("model " + record.calibration_model_id);
      parsed->id = stored->id;
      model = std::make_shared<const agent::local::FusionModel>(std::move(parsed).value());
    } else if (stored.status().code() != StatusCode::kNotFound) {
      return stored.status();
    } else {
      const auto& cold = a.config().local.fusion_model ? *a.config().local.fusion_model
                                                       : agent::local::ColdDefaultFusionModel();
      if (cold.id != record.calibration_model_id)
        return FailedPrecondition("event " + record.event_id + " was answered with fusion model '" +
                                  record.calibration_model_id + "', which is neither stored in namespace '" +
                                  record.ns + "' nor this configuration's cold model ('" + cold.id + "')");
    }
    models_.emplace(key, model);
    return model;
  }

  memory::DecisionLog& log_;
  const ReplayFlags& flags_;
  std::map<std::string, std::unique_ptr<agent::Agent>> agents_;
  std::map<std::string, std::shared_ptr<const agent::local::FusionModel>> models_;
};

int RunReplay(memory::DecisionLog& log, const DecisionsOptions& o, const ReplayFlags& flags) {
  const std::string ns = o.ns.empty() ? "default" : o.ns;
  Replayer replayer(log, flags);
  if (!flags.event_id.empty()) {
    auto record = log.Get(ns, flags.event_id);
    if (!record.ok()) return Fail(record.status());
    auto inputs = log.Inputs(record->ns, record->event_id);
    auto same = inputs.ok() ? replayer.Replay(*record, *inputs) : Result<bool>(inputs.status());
    if (!same.ok()) {
      std::printf("NOT REPLAYED %s: %s\n", flags.event_id.c_str(), same.status().ToString().c_str());
      return kDiffers;
    }
    return *same ? 0 : kDiffers;
  }
  memory::DecisionQuery q;
  q.ns = ns;
  q.session_id = flags.session;
  q.from = flags.from;
  q.to = flags.to;
  q.limit = kPageSize;
  long long same = 0, differ = 0, no_inputs = 0, not_replayed = 0;
  while (true) {
    auto page = log.List(q);
    if (!page.ok()) return Fail(page.status());
    for (const auto& r : page->records) {
      auto inputs = log.Inputs(r.ns, r.event_id);
      if (!inputs.ok() && inputs.status().code() == StatusCode::kNotFound) {
        ++no_inputs;  // decisions.keep_inputs left them out, or they were pruned
        continue;
      }
      auto result = inputs.ok() ? replayer.Replay(r, *inputs) : Result<bool>(inputs.status());
      if (result.ok()) {
        ++(*result ? same : differ);
      } else {
        ++not_replayed;
        std::printf("NOT REPLAYED %s: %s\n", r.event_id.c_str(), result.status().ToString().c_str());
      }
    }
    std::fprintf(stderr, "replayed %lld...\n", same + differ);
    if (page->next_seq == 0) break;
    q.after_seq = page->next_seq;
  }
  std::printf("%lld replayed: %lld the same, %lld different; %lld not replayed; %lld without kept inputs\n",
              same + differ, same, differ, not_replayed, no_inputs);
  return differ > 0 || not_replayed > 0 ? kDiffers : 0;
}

}  // namespace

void AddDecisionsReplayCommand(CLI::App& root, std::shared_ptr<const DecisionsOptions> options,
                               int& exit_code) {
  auto flags = std::make_shared<ReplayFlags>();
  CLI::App* replay = root.add_subcommand(
      "replay",
      "Run stored decisions again from their kept inputs, under the configuration they name (or "
      "--config), and print what differs");
  replay->add_option("event_id", flags->event_id, "one event (default: every record matching the filters)");
  replay->add_option("--session", flags->session, "only this worker session");
  replay->add_option("--from", flags->from, "capture time (seconds), inclusive");
  replay->add_option("--to", flags->to, "capture time (seconds), exclusive");
  replay->add_option("--config", flags->config,
                     "replay under this agent configuration instead (a what-if): the YAML of `locomem "
                     "predict --config`, or a service config with an agent: section");
  replay->add_option("--tolerance", flags->tolerance, "largest probability difference counted as the same")
      ->check(CLI::NonNegativeNumber);
  replay->callback([options, flags, &exit_code] {
    if (options->db.empty() && options->postgres.empty()) {
      std::fprintf(
          stderr,
          "locomem decisions replay: --db PATH (the LTM database file) or --postgres DSN is required\n");
      exit_code = kUsage;
      return;
    }
    auto log = OpenDecisionLog(*options);
    if (!log.ok()) {
      exit_code = Fail(log.status());
      return;
    }
    exit_code = RunReplay(**log, *options, *flags);
  });
}

}  // namespace locomem::cli
