// The openai recogniser's fallback to the embedded one (fallback_recognizer.h),
// with the circuit breaker and deadline reserve of the perception fallback
// (fallback_gate.h).
#include "locomem/agent/speech/fallback_recognizer.h"

#include <spdlog/spdlog.h>

#include <string>
#include <utility>

#include "../fallback_gate.h"
#include "locomem/agent/circuit_breaker.h"

namespace locomem::agent::speech {
namespace {

class FallbackRecognizer final : public SpeechRecognizer {
 public:
  FallbackRecognizer(std::shared_ptr<SpeechRecognizer> primary, std::shared_ptr<SpeechRecognizer> fallback,
                     const FallbackConfig& cfg, FallbackObserver* observer)
      : primary_(std::move(primary)),
        fallback_(std::move(fallback)),
        reserve_(cfg.reserve),
        observer_(observer),
        breaker_(cfg.circuit_failures, cfg.circuit_open) {
    WatchBreaker(breaker_, std::string(primary_->name()), observer_);
  }

  [[nodiscard]] std::string_view name() const override { return primary_->name(); }

  Result<Transcript> Transcribe(const Audio& audio, const RecognizeOptions& options) override {
    const std::string primary_name(primary_->name());
    const std::string fallback_name(fallback_->name());
    const FallbackGate gate = OpenFallbackGate(breaker_, primary_name, options.deadline, reserve_);
    std::string failure, label;
    if (!gate.skip) {
      RecognizeOptions po = options;
      po.deadline = gate.primary_deadline;
      auto t = primary_->Transcribe(audio, po);
      if (t.ok()) {
        breaker_.Success();
        return t;
      }
      if (t.status().code() == StatusCode::kInvalidArgument) {
        // About the audio itself (nothing heard, refused upload): the
        // server is healthy and the fallback would not do better.
        breaker_.Success();
        return t.status();
      }
      breaker_.Failure();
      label = std::string(StatusCodeName(t.status().code()));
      failure = primary_name + " failed" + (gate.permit.probe ? " (circuit probe)" : "") + ": " +
                t.status().ToString();
      spdlog::warn("{}; {} answers", failure, fallback_name);
    } else {
      label = gate.label;
      failure = gate.text;
    }
    auto fb = fallback_->Transcribe(audio, options);
    if (!fb.ok())
      return Status(fb.status().code(),
                    fallback_name + " fallback failed too (" + failure + "): " + fb.status().message());
    if (observer_) observer_->OnFallback(primary_name, fallback_name, label);
    fb->fallback_reason = failure + "; " + fallback_name + " answered";
    return fb;
  }

 private:
  const std::shared_ptr<SpeechRecognizer> primary_;
  const std::shared_ptr<SpeechRecognizer> fallback_;
  const std::chrono::milliseconds reserve_;
  FallbackObserver* const observer_;
  CircuitBreaker breaker_;
};

}  // namespace

std::shared_ptr<SpeechRecognizer> MakeFallbackRecognizer(std::shared_ptr<SpeechRecognizer> primary,
                                                         std::shared_ptr<SpeechRecognizer> fallback,
                                                         const FallbackConfig& cfg,
                                                         FallbackObserver* observer) {
  return std::make_shared<FallbackRecognizer>(std::move(primary), std::move(fallback), cfg, observer);
}

}  // namespace locomem::agent::speech
