// locomem-synth: writes a synthetic dataset in the reference format, and
// optionally its commands spoken (flite + sox) with site noise.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "locomem/logging.h"
#include "locomem/synth/speech.h"
#include "locomem/synth/synth.h"

namespace {

// The commands of an existing dataset (DIR/data.json): id and text.
locomem::Result<std::vector<locomem::synth::Utterance>> CommandsOf(const std::string& dir) {
  std::ifstream in(dir + "/data.json");
  if (!in) return locomem::NotFound("cannot read " + dir + "/data.json");
  const nlohmann::json data = nlohmann::json::parse(in, nullptr, false);
  if (!data.is_array()) return locomem::InvalidArgument(dir + "/data.json is not a JSON array of events");
  std::vector<locomem::synth::Utterance> out;
  for (const auto& e : data) {
    if (!e.is_object() || !e.contains("id") || !e.contains("command") || !e["id"].is_string() ||
        !e["command"].is_string())
      return locomem::InvalidArgument(dir + "/data.json: an event lacks a string id or command");
    out.push_back({e["id"].get<std::string>(), e["command"].get<std::string>()});
  }
  return out;
}

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // Logs go to stderr: stdout carries only this program's output.
  (void)locomem::ConfigureLogging("locomem-synth");
  CLI::App app{"locomem-synth: render a synthetic construction-site walk (data.json + images/<id>.jpg)"};
  std::string out;
  locomem::synth::WalkOptions options;
  bool audio = false;
  std::string speak_dataset;
  std::string voices = "slt,rms,awb";
  std::string speeds = "1.0";
  locomem::synth::SpeechPlan plan;
  app.add_option("--out", out, "output directory (created)")->required();
  app.add_option("--events", options.events, "number of events")->check(CLI::Range(1, 100000));
  app.add_option("--seed", options.seed, "random seed (output is a pure function of it)");
  app.add_flag("--audio", audio,
               "also speak every command: OUT/audio/<id>.wav (16 kHz) with reference.trn and manifest.tsv "
               "(needs flite and sox)");
  app.add_option("--speak-dataset", speak_dataset,
                 "speak the commands of DIR/data.json into OUT (no walk is rendered)");
  app.add_option("--voices", voices, "comma list of flite voices, rotated over the events")
      ->capture_default_str();
  app.add_option("--speeds", speeds, "comma list of tempo factors in [0.5, 2]")->capture_default_str();
  app.add_option("--noise", plan.noise, "none | pink | site")->check(CLI::IsMember({"none", "pink", "site"}));
  app.add_option("--snr", plan.snr_db, "speech-to-noise RMS ratio in dB (with --noise)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  plan.voices = SplitList(voices);
  plan.speeds.clear();
  for (const std::string& s : SplitList(speeds)) {
    try {
      plan.speeds.push_back(std::stod(s));
    } catch (const std::exception&) {
      std::fprintf(stderr, "locomem-synth: --speeds: '%s' is not a number\n", s.c_str());
      return 2;
    }
  }
  plan.seed = options.seed;
  std::vector<locomem::synth::Utterance> utterances;
  std::string audio_dir = out + "/audio";
  if (!speak_dataset.empty()) {
    auto commands = CommandsOf(speak_dataset);
    if (!commands.ok()) {
      std::fprintf(stderr, "locomem-synth: %s\n", commands.status().ToString().c_str());
      return 1;
    }
    utterances = std::move(commands).value();
    audio_dir = out;
  } else {
    auto events = locomem::synth::WriteDataset(out, options);
    if (!events.ok()) {
      std::fprintf(stderr, "locomem-synth: %s\n", events.status().ToString().c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote %zu events to %s\n", events->size(), out.c_str());
    if (!audio) return 0;
    for (const auto& e : *events) utterances.push_back({e.id, e.command});
  }
  auto written = locomem::synth::WriteSpeech(audio_dir, utterances, plan);
  if (!written.ok()) {
    std::fprintf(stderr, "locomem-synth: %s\n", written.status().ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "spoke %d commands into %s\n", *written, audio_dir.c_str());
  return 0;
}
