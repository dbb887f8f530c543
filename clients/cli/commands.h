// Registration of the `locomem` subcommands. Each lives in cmd_<name>.cc and
// adds itself to the CLI11 app; the callback stores the exit code in `exit_code`.
#pragma once

#include <CLI/CLI.hpp>

#include "locomem/config/environment.h"

namespace locomem::cli {

/// `locomem predict`: one event in-process.
void AddPredictCommand(CLI::App& app, int& exit_code, const config::Environment& env);
/// `locomem eval`: replay a recording and measure.
void AddEvalCommand(CLI::App& app, int& exit_code, const config::Environment& env);
/// `locomem transcribe FILE...`: speech recognition of utterances.
void AddTranscribeCommand(CLI::App& app, int& exit_code);
/// `locomem memory ...`: LTM/STM administration and calibration import.
void AddMemoryCommand(CLI::App& app, int& exit_code, const config::Environment& env);
/// `locomem memory import`: site calibration import (cmd_memory_import.cc);
/// registered by AddMemoryCommand on the `memory` subcommand.
void AddMemoryImportCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env);

/// `locomem memory fit`: fits the fusion model on a labelled walk
/// (cmd_memory_fit.cc); registered by AddMemoryCommand.
void AddMemoryFitCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env);

/// `locomem memory migrate`: copies LTM between SQLite and PostgreSQL and
/// verifies it (cmd_memory_migrate.cc); registered by AddMemoryCommand.
void AddMemoryMigrateCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env);

}  // namespace locomem::cli
