// `locomem transcribe FILE...`: what the configured recogniser hears in each
// utterance, how sure it is and how long it took; optionally as an sclite
// hypothesis file (one "text (id)" line per file, id = the file's stem).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "agent_config_file.h"
#include "commands.h"
#include "locomem/agent/agent_config.h"
#include "locomem/agent/speech/speech_config.h"

namespace locomem::cli {
namespace {

struct TranscribeArgs {
  std::vector<std::string> files;
  std::string config;
  std::string language_model;     // empty: the config's
  std::string decoder_options;    // empty: the config's
  std::string noise_suppression;  // empty: the config's
  std::string trn;
  bool json = false;
};

Result<std::string> Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<agent::speech::SpeechConfig> LoadSpeechConfig(const TranscribeArgs& a) {
  // As every subcommand: the file, then the environment (LOCOMEM_ASR_API_KEY, ...).
  LOCOMEM_ASSIGN_OR_RETURN(agent::AgentConfig cfg,
                           LoadAgentConfigFile(a.config, config::Environment::FromProcess()));
  if (!a.language_model.empty()) cfg.speech.pocketsphinx.language_model = a.language_model;
  if (!a.decoder_options.empty()) cfg.speech.pocketsphinx.decoder_options = a.decoder_options;
  if (!a.noise_suppression.empty()) cfg.speech.pocketsphinx.noise_suppression = a.noise_suppression;
  cfg.speech.preload = true;  // load time is not recognition time
  return cfg.speech;
}

int Run(const TranscribeArgs& a) {
  auto cfg = LoadSpeechConfig(a);
  if (!cfg.ok()) {
    std::cerr << "error: " << cfg.status().ToString() << "\n";
    return 2;
  }
  if (cfg->recognizer == agent::speech::RecognizerKind::kNone) {
    std::cerr << "error: speech.recognizer is none in " << a.config << "\n";
    return 2;
  }
  const auto load_start = std::chrono::steady_clock::now();
  auto recognizer = agent::speech::MakeSpeechRecognizer(*cfg);
  if (!recognizer.ok()) {
    std::cerr << "error: " << recognizer.status().ToString() << "\n";
    return 1;
  }
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start).count();
  if (!a.json) std::fprintf(stderr, "models loaded in %.0f ms\n", load_ms);
  std::ofstream trn;
  if (!a.trn.empty()) {
    trn.open(a.trn, std::ios::trunc);
    if (!trn) {
      std::cerr << "error: cannot write " << a.trn << "\n";
      return 1;
    }
  }
  int failures = 0;
  for (const std::string& file : a.files) {
    const std::string id = std::filesystem::path(file).stem().string();
    auto bytes = Slurp(file);
    Result<agent::speech::Transcript> t = bytes.status();
    if (bytes.ok()) {
      auto audio = agent::speech::DecodeAudio(*bytes, cfg->limits);
      t = audio.ok() ? (*recognizer)->Transcribe(*audio, {})
                     : Result<agent::speech::Transcript>(audio.status());
    }
    if (!t.ok()) {
      ++failures;
      std::cerr << file << ": " << t.status().ToString() << "\n";
      if (trn.is_open()) trn << " (" << id << ")\n";  // an empty hypothesis: every word deleted
      continue;
    }
    if (trn.is_open()) trn << t->text << " (" << id << ")\n";
    if (a.json) {
      std::cout << nlohmann::json{{"file", file},
                                  {"text", t->text},
                                  {"confidence", t->confidence},
                                  {"recognizer", t->recognizer},
                                  {"audioSeconds", t->audio_seconds},
                                  {"decodeMs", t->decode_ms}}
                       .dump()
                << "\n";
    } else {
      std::printf("%s\t%s\t%.2f\t%.2f s\t%.1f ms\n", file.c_str(), t->text.c_str(), t->confidence,
                  t->audio_seconds, t->decode_ms);
    }
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

void AddTranscribeCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<TranscribeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "transcribe", "Recognise spoken commands (WAV or Ogg/Opus): text, confidence, timing per file");
  cmd->add_option("files", args->files, "utterances (WAV PCM 16-bit or Ogg/Opus)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--config", args->config, "agent YAML (its speech: mapping)")->check(CLI::ExistingFile);
  cmd->add_option("--language-model", args->language_model,
                  "domain | generic (default: the config's, domain)")
      ->check(CLI::IsMember({"domain", "generic"}));
  cmd->add_option("--decoder-options", args->decoder_options,
                  "PocketSphinx flags over the defaults, e.g. \"-beam 1e-60 -lw 8\" (default: the config's)");
  cmd->add_option("--noise-suppression", args->noise_suppression,
                  "off | low | moderate | high | very_high (default: the config's, high)")
      ->check(CLI::IsMember({"off", "low", "moderate", "high", "very_high"}));
  cmd->add_option("--trn", args->trn, "also write an sclite hypothesis file (\"text (id)\" per file)");
  cmd->add_flag("--json", args->json, "one JSON object per file");
  cmd->callback([args, &exit_code] { exit_code = Run(*args); });
}

}  // namespace locomem::cli
