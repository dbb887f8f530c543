// `locomem predict`: one event through the agent in-process, with the
// embedded memory (an in-memory store, or a SQLite file with --db).
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "agent_config_file.h"
#include "commands.h"
#include "locomem/agent/agent.h"
#include "locomem/agent/backend_kind.h"
#include "locomem/agent/speech/hearing.h"
#include "locomem/condition.h"
#include "locomem/config/section.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/service/result_convert.h"

namespace locomem::cli {
namespace {

struct PredictArgs {
  std::string grid;
  std::vector<std::string> frames;
  std::string command;
  std::string audio;        // the spoken command (WAV or Ogg/Opus); the text wins when both are given
  std::string session;      // empty: a new session of this invocation (NewSessionId)
  double timestamp = -1.0;  // < 0: now (Unix time)
  std::string backend;
  std::string condition;
  std::string config;
  std::string db = ":memory:";
  bool json = false;
  bool no_guard = false;
};

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<agent::AgentConfig> LoadConfig(const PredictArgs& a, const config::Environment& env) {
  LOCOMEM_ASSIGN_OR_RETURN(agent::AgentConfig cfg, LoadAgentConfigFile(a.config, env));
  if (!a.backend.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(cfg.backend, agent::ParseBackendKind(a.backend, "--backend"));
    // One event and exit: the cascade's revision would come after the answer is printed.
    if (cfg.backend == agent::BackendKind::kCascade)
      return config::InvalidValue("--backend", "one of local or openai", a.backend);
  }
  if (!a.condition.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(cfg.pipeline.condition, ParseCondition(a.condition, "--condition"));
  }
  if (a.no_guard) cfg.pipeline.guard_enabled = false;
  return cfg;
}

/// "cli-<unix seconds>-<pid>": each invocation is its own worker session
/// unless --session names one (the STM of the in-process memory lives only as
/// long as the invocation anyway), never a shared default.
std::string NewSessionId() {
  const auto now =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch());
  return "cli-" + std::to_string(now.count()) + "-" + std::to_string(::getpid());
}

Result<agent::PredictionResult> Run(const PredictArgs& a, const config::Environment& env) {
  LOCOMEM_ASSIGN_OR_RETURN(agent::AgentConfig cfg, LoadConfig(a, env));
  const auto t0 = std::chrono::steady_clock::now();
  agent::Event ev;
  if (!a.grid.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string bytes, ReadFile(a.grid));
    LOCOMEM_ASSIGN_OR_RETURN(ev.frames, agent::DecodeGrid(bytes));
  } else {
    std::vector<std::string> frames;
    for (const std::string& f : a.frames) {
      LOCOMEM_ASSIGN_OR_RETURN(std::string bytes, ReadFile(f));
      frames.push_back(std::move(bytes));
    }
    LOCOMEM_ASSIGN_OR_RETURN(ev.frames, agent::DecodeFrames(frames));
  }
  const double decode_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ev.session_id = a.session.empty() ? NewSessionId() : a.session;
  ev.command = a.command;
  ev.timestamp =
      a.timestamp >= 0
          ? a.timestamp
          : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();

  memory::EmbeddedMemoryConfig mcfg;
  mcfg.db_path = a.db;
  auto mem = memory::EmbeddedMemory::Open(mcfg);
  if (!mem.ok()) return mem.status().WithContext("memory");
  agent::AgentOptions ao;
  ao.memory = std::shared_ptr<memory::MemoryBackend>(std::move(mem).value());
  LOCOMEM_ASSIGN_OR_RETURN(auto agent, agent::Agent::Create(cfg, std::move(ao)));
  agent::PredictOptions call;
  if (!a.audio.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(call.audio, ReadFile(a.audio));
  }
  call.wait_for_llm = true;  // the cascade: print its final answer
  LOCOMEM_ASSIGN_OR_RETURN(agent::AgentAnswer answer, agent->Predict(std::move(ev), call));
  agent::PredictionResult& r = answer.result;
  r.timings.insert(r.timings.begin(), agent::StageTiming{"decode", decode_ms});
  if (answer.asr_ms >= 0) r.timings.insert(r.timings.begin() + 1, agent::StageTiming{"asr", answer.asr_ms});
  return std::move(r);
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << v;
  return os.str();
}

void PrintHuman(const agent::PredictionResult& r) {
  if (r.heard) std::cout << "speech:      " << agent::speech::DescribeHearing(*r.heard) << "\n";
  std::cout << "session:     " << r.session_id << "\n"
            << "mode:        " << ModeName(r.final.mode) << "\n"
            << "confidence:  " << Num(r.final.scores.confidence) << "\n"
            << "clarity:     " << Num(r.clarity) << " (threshold " << Num(r.threshold)
            << (r.refined ? ", refined with " + std::to_string(r.retrieved.size()) + " LTM event(s)"
                          : ", not refined")
            << ")\n"
            << "scores:      vagueness " << Num(r.final.scores.vagueness) << ", discrepancy "
            << Num(r.final.scores.discrepancy) << ", importance " << Num(r.final.scores.importance) << "\n"
            << "backend:     " << r.backend << " (" << agent::ConditionName(r.condition) << ")"
            << (r.degraded ? ", degraded" : "") << "\n";
  if (!r.guard.reason.empty()) std::cout << "guard:       " << r.guard.reason << "\n";
  if (r.guard.needs_confirmation)
    std::cout << "confirm:     needs confirmation: the guard answered the conservative mode\n";
  if (!r.fallback_reason.empty()) std::cout << "note:        " << r.fallback_reason << "\n";
  std::cout << "summary:     " << r.final.short_summary << "\n"
            << "reasoning:\n"
            << r.final.chain_of_thought << "\n";
}

}  // namespace

void AddPredictCommand(CLI::App& app, int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand("predict", "Predict the locomotion mode of one event in-process");
  auto* grid = cmd->add_option("--grid", args->grid, "3x3 grid image (JPEG/PNG)")->check(CLI::ExistingFile);
  auto* frames =
      cmd->add_option("--frames", args->frames, "nine frame images (JPEG/PNG), chronological")->expected(9);
  grid->excludes(frames);
  frames->excludes(grid);
  auto* command = cmd->add_option("--command", args->command, "the spoken command as text");
  auto* audio =
      cmd->add_option("--audio", args->audio, "the spoken command as audio (WAV PCM 16-bit or Ogg/Opus)")
          ->check(CLI::ExistingFile);
  cmd->add_option("--session", args->session,
                  "worker session id (default: a new session per invocation, cli-<unix time>-<pid>)");
  cmd->add_option("--timestamp", args->timestamp, "capture time in seconds (default: now)");
  cmd->add_option("--backend", args->backend, "perception backend: local or openai");
  cmd->add_option("--condition", args->condition,
                  AcceptedConditionNames() + " (default from config: stm+ltm)");
  cmd->add_option("--config", args->config, "YAML config (an `agent:` mapping)")->check(CLI::ExistingFile);
  cmd->add_option("--db", args->db, "SQLite file of the long-term memory")->capture_default_str();
  cmd->add_flag("--no-guard", args->no_guard, "disable the safety guard (ablations)");
  cmd->add_flag("--json", args->json, "print the result as the API's JSON");
  cmd->callback([args, &exit_code, &env, grid, frames, command, audio] {
    if (grid->count() == 0 && frames->count() == 0) {
      std::cerr << "error: one of --grid or --frames is required\n";
      exit_code = 2;
      return;
    }
    if (command->count() == 0 && audio->count() == 0) {
      std::cerr << "error: one of --command or --audio is required\n";
      exit_code = 2;
      return;
    }
    auto r = Run(*args, env);
    if (!r.ok()) {
      std::cerr << "error: " << r.status().ToString() << "\n";
      exit_code =
          r.status().code() == StatusCode::kInvalidArgument || r.status().code() == StatusCode::kNotFound ? 2
                                                                                                          : 1;
      return;
    }
    if (args->json) {
      // The API's JSON, as REST answers it (the protobuf JSON mapping), indented.
      auto json = service::ApiJson(service::PredictResultToProto(*r));
      if (!json.ok()) {
        std::cerr << "error: " << json.status().ToString() << "\n";
        exit_code = 1;
        return;
      }
      std::cout << nlohmann::json::parse(*json).dump(2) << "\n";
    } else {
      PrintHuman(*r);
    }
    exit_code = 0;
  });
}

}  // namespace locomem::cli
