#include "locomem/agent/speech/speech_config.h"

#include <functional>
#include <mutex>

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

Status ValidateSpeechConfig(const SpeechConfig& cfg) {
  if (cfg.recognizer != "pocketsphinx" && cfg.recognizer != "none")
    return InvalidArgument("speech.recognizer must be pocketsphinx or none, not '" + cfg.recognizer + "'");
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

Result<std::shared_ptr<SpeechRecognizer>> MakeSpeechRecognizer(const SpeechConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(ValidateSpeechConfig(cfg));
  if (cfg.recognizer == "none") return std::shared_ptr<SpeechRecognizer>();
  if (cfg.preload) return MakePocketSphinxRecognizer(cfg.pocketsphinx);
  LOCOMEM_RETURN_IF_ERROR(ValidatePocketSphinxConfig(cfg.pocketsphinx));
  return std::shared_ptr<SpeechRecognizer>(std::make_shared<LazyRecognizer>(
      "pocketsphinx", [ps = cfg.pocketsphinx] { return MakePocketSphinxRecognizer(ps); }));
}

}  // namespace locomem::agent::speech
