// locomem-synth: writes a synthetic dataset in the reference format.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "locomem/logging.h"
#include "locomem/synth/synth.h"

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-synth");
  CLI::App app{"locomem-synth: render a synthetic construction-site walk (data.json + images/<id>.jpg)"};
  std::string out;
  locomem::synth::WalkOptions options;
  app.add_option("--out", out, "output directory (created)")->required();
  app.add_option("--events", options.events, "number of events")->check(CLI::Range(1, 100000));
  app.add_option("--seed", options.seed, "random seed (output is a pure function of it)");
  CLI11_PARSE(app, argc, argv);
  auto events = locomem::synth::WriteDataset(out, options);
  if (!events.ok()) {
    std::fprintf(stderr, "locomem-synth: %s\n", events.status().ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %zu events to %s\n", events->size(), out.c_str());
  return 0;
}
