// Registration of the `locomem` subcommands. Each lives in cmd_<name>.cc and
// adds itself to the CLI11 app; the callback stores the exit code in `exit_code`.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "locomem/config/environment.h"
#include "locomem/memory/decision.h"
#include "locomem/modes.h"
#include "locomem/status.h"

namespace locomem::cli {

/// `locomem predict`: one event in-process.
void AddPredictCommand(CLI::App& app, int& exit_code, const config::Environment& env);
/// `locomem eval`: replay a recording and measure.
void AddEvalCommand(CLI::App& app, int& exit_code, const config::Environment& env);
/// `locomem transcribe FILE...`: speech recognition of utterances.
void AddTranscribeCommand(CLI::App& app, int& exit_code);
/// `locomem memory ...`: LTM/STM administration and calibration import.
void AddMemoryCommand(CLI::App& app, int& exit_code, const config::Environment& env);
struct MemoryOptions;  // memory_link.h

/// `locomem memory import`: site calibration import (cmd_memory_import.cc);
/// registered by AddMemoryCommand on the `memory` subcommand. It reads the
/// memory from the group's `options` (--db / --target), as every subcommand does.
void AddMemoryImportCommand(CLI::App& memory_app, std::shared_ptr<const MemoryOptions> options,
                            int& exit_code, const config::Environment& env);

/// `locomem memory fit`: fits the fusion model on a labelled walk
/// (cmd_memory_fit.cc); registered by AddMemoryCommand.
void AddMemoryFitCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env);

/// `locomem decisions ...`: the decision records of a database file
/// (cmd_decisions.cc): list, show, export, verify.
void AddDecisionsCommand(CLI::App& app, int& exit_code);

/// The options of `locomem decisions` that its subcommands share.
struct DecisionsOptions {
  std::string db;        ///< the LTM database file
  std::string postgres;  ///< or: the PostgreSQL LTM database (a libpq DSN or URI)
  std::string ns;        ///< empty: "default" for list/show/export/report, every namespace for verify
};

/// The reader of the records `o` names (--db or --postgres); INVALID_ARGUMENT
/// when it names neither (cmd_decisions.cc).
Result<std::unique_ptr<memory::DecisionLog>> OpenDecisionLog(const DecisionsOptions& o);

/// `locomem decisions report`: a session's incident timeline as one HTML page
/// (cmd_decisions_report.cc); registered by AddDecisionsCommand.
void AddDecisionsReportCommand(CLI::App& decisions_app, std::shared_ptr<const DecisionsOptions> options,
                               int& exit_code);

/// `locomem decisions replay`: stored decisions run again from their kept
/// inputs (cmd_decisions_replay.cc); registered by AddDecisionsCommand.
void AddDecisionsReplayCommand(CLI::App& decisions_app, std::shared_ptr<const DecisionsOptions> options,
                               int& exit_code);

/// A mode argument: display name ("Stair Descension"), abbreviation ("SDsc")
/// or number (1-12); INVALID_ARGUMENT otherwise (mode_arg.cc).
Result<Mode> ParseModeArg(const std::string& text);

/// `locomem memory migrate`: copies LTM between SQLite and PostgreSQL and
/// verifies it (cmd_memory_migrate.cc); registered by AddMemoryCommand.
void AddMemoryMigrateCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env);

}  // namespace locomem::cli
