#include "locomem/agent/speech/speech_config.h"

#include <functional>
#include <mutex>

#include "locomem/agent/speech/fallback_recognizer.h"
#include "locomem/agent/speech/openai_transcriber.h"
#include "locomem/agent/speech/pocketsphinx_recognizer.h"

namespace locomem::agent::speech {
namespace {

/// Makes the real recogniser on the first utterance (once per process).
class LazyRecognizer final : public SpeechRecognizer {
 public:
  using Factory = std::function<Result<std::shared_ptr<SpeechRecognizer>>()>;
  LazyRecognizer(std::string name, Factory make) : name_(std::move(name)), make_(std::move(make)) {}

  [[nodiscard]] std::string_view name() const override { return name_; }

  Result<Transcript> Transcribe(const Audio& audio, const RecognizeOptions& options) override {
    std::call_once(once_, [this] {
      auto made = make_();
      if (made.ok()) {
        inner_ = std::move(made).value();
      } else {
        failure_ = made.status();
      }
    });
    if (!inner_) return failure_;
    return inner_->Transcribe(audio, options);
  }

 private:
  const std::string name_;
  const Factory make_;
  std::once_flag once_;
  std::shared_ptr<SpeechRecognizer> inner_;  // written once under once_
  Status failure_;
};

}  // namespace

const std::vector<std::pair<std::string, RecognizerKind>>& RecognizerKindNames() {
  static const std::vector<std::pair<std::string, RecognizerKind>> kNames = {
      {"pocketsphinx", RecognizerKind::kPocketSphinx},
      {"openai", RecognizerKind::kOpenAi},
      {"none", RecognizerKind::kNone},
  };
  return kNames;
}

std::string_view RecognizerKindName(RecognizerKind kind) {
  for (const auto& [name, value] : RecognizerKindNames())
    if (value == kind) return name;
  return "none";  // unreachable: every kind is in the table
}

Status ValidateSpeechConfig(const SpeechConfig& cfg) {
  if (cfg.recognizer == RecognizerKind::kOpenAi) {
    LOCOMEM_RETURN_IF_ERROR(ValidateTranscriptionConfig(cfg.openai));
    LOCOMEM_RETURN_IF_ERROR(ValidateFallbackConfig(cfg.fallback).WithContext("speech"));
  }
  const AudioLimits& l = cfg.limits;
  if (!(l.max_seconds > 0 && l.max_seconds <= 60))
    return InvalidArgument("speech.max_audio_seconds must be in (0, 60]");
  if (!(l.min_seconds >= 0 && l.min_seconds < l.max_seconds))
    return InvalidArgument("speech.min_audio_seconds must be in [0, max_audio_seconds)");
  if (l.max_bytes < 1024 || l.max_bytes > (64u << 20))
    return InvalidArgument("speech.max_audio_bytes must be in [1024, 67108864]");
  if (!(l.silence_dbfs < 0 && l.silence_dbfs >= -120))
    return InvalidArgument("speech.silence_dbfs must be in [-120, 0)");
  return Status::Ok();
}

Result<std::shared_ptr<SpeechRecognizer>> MakeSpeechRecognizer(const SpeechConfig& cfg,
                                                               FallbackObserver* observer) {
  LOCOMEM_RETURN_IF_ERROR(ValidateSpeechConfig(cfg));
  if (cfg.recognizer == RecognizerKind::kNone) return std::shared_ptr<SpeechRecognizer>();
  std::shared_ptr<SpeechRecognizer> embedded;
  const bool embedded_needed = cfg.recognizer == RecognizerKind::kPocketSphinx || cfg.fallback.enabled;
  if (embedded_needed && cfg.preload) {
    LOCOMEM_ASSIGN_OR_RETURN(embedded, MakePocketSphinxRecognizer(cfg.pocketsphinx));
  } else if (embedded_needed) {
    LOCOMEM_RETURN_IF_ERROR(ValidatePocketSphinxConfig(cfg.pocketsphinx));
    embedded = std::make_shared<LazyRecognizer>(
        "pocketsphinx", [ps = cfg.pocketsphinx] { return MakePocketSphinxRecognizer(ps); });
  }
  if (cfg.recognizer == RecognizerKind::kPocketSphinx) return embedded;
  LOCOMEM_ASSIGN_OR_RETURN(auto remote, MakeOpenAiTranscriber(cfg.openai));
  if (!cfg.fallback.enabled) return remote;
  return MakeFallbackRecognizer(std::move(remote), std::move(embedded), cfg.fallback, observer);
}

}  // namespace locomem::agent::speech
