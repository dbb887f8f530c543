// `locomem`: predict, replay/eval and memory administration from the shell.
#include <CLI/CLI.hpp>

#include "commands.h"
#include "locomem/agent/image_threads.h"

int main(int argc, char** argv) {
  // Events are decoded and analysed one after another on few tiny images:
  // OpenCV's thread pool would only spin (agent/image_threads.h).
  (void)locomem::agent::SetImageLibraryThreads(1);
  CLI::App app{"locomem: locomotion-mode prediction with memory for powered exoskeletons"};
  app.require_subcommand(1);
  int exit_code = 0;
#if defined(LOCOMEM_CLI_HAS_PREDICT)
  locomem::cli::AddPredictCommand(app, exit_code);
#endif
#if defined(LOCOMEM_CLI_HAS_EVAL)
  locomem::cli::AddEvalCommand(app, exit_code);
#endif
#if defined(LOCOMEM_CLI_HAS_TRANSCRIBE)
  locomem::cli::AddTranscribeCommand(app, exit_code);
#endif
#if defined(LOCOMEM_CLI_HAS_MEMORY)
  locomem::cli::AddMemoryCommand(app, exit_code);
#endif
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
