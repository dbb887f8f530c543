// `locomem`: predict, replay/eval and memory administration from the shell.
#include <CLI/CLI.hpp>

#include "commands.h"
#include "locomem/agent/image_threads.h"
#include "locomem/logging.h"

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem");
  // Events are decoded and analysed one after another on few tiny images:
  // OpenCV's thread pool would only spin (agent/image_threads.h).
  (void)locomem::agent::SetImageLibraryThreads(1);
  CLI::App app{"locomem: locomotion-mode prediction with memory for powered exoskeletons"};
  app.require_subcommand(1);
  int exit_code = 0;
  // The one place this program reads its environment (docs/DEPLOYMENT.md lists the variables).
  const auto env = locomem::config::Environment::FromProcess();
  locomem::cli::AddPredictCommand(app, exit_code, env);
  locomem::cli::AddEvalCommand(app, exit_code, env);
  locomem::cli::AddTranscribeCommand(app, exit_code);
  locomem::cli::AddMemoryCommand(app, exit_code, env);
  locomem::cli::AddDecisionsCommand(app, exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
