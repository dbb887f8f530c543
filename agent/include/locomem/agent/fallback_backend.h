// FallbackBackend: a primary perception backend (the LLM, `openai`) with a
// fallback (the `local` backend) that answers when the primary cannot.
//
// Per call (Perceive and Refine alike):
//  1. the circuit breaker (circuit_breaker.h) is asked for a permit; while it
//     is open (after `circuit_failures` consecutive failures, for
//     `circuit_open`) the primary is skipped, then one probe call goes
//     through (half-open) and its success closes the breaker;
//  2. the primary gets the request deadline minus `reserve`, the time kept
//     for the fallback; when less than that is left it is skipped;
//  3. the primary's answer must pass ValidatePerception; any error after its
//     own bounded retries (UNAVAILABLE, DEADLINE_EXCEEDED, INVALID_ARGUMENT
//     for a bad record, ...) counts as a breaker failure;
//  4. otherwise the fallback answers with the full deadline. The output then
//     names it in `answered_by` and says why in `fallback_reason`, e.g.
//     "openai failed: UNAVAILABLE: LLM server answered HTTP 500 after 2
//     attempt(s): ...; local answered" or "openai skipped: circuit open for
//     another 29.4 s after 3 consecutive failures; local answered".
// When the fallback fails too, its error is returned with the primary's
// failure in the message.
//
// name() is the primary's name: the pipeline reports `answered_by` when the
// fallback answered. Ownership: shares both backends. Thread safety: calls
// may run concurrently (the backends are thread-safe, the breaker is locked);
// the observer is borrowed and must outlive the backend.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "locomem/agent/circuit_breaker.h"
#include "locomem/agent/fallback_config.h"
#include "locomem/agent/perception_backend.h"
#include "locomem/status.h"

namespace locomem::agent {

class FallbackBackend final : public PerceptionBackend {
 public:
  /// Both backends non-null. `now` injects the breaker's clock (tests).
  FallbackBackend(std::shared_ptr<PerceptionBackend> primary, std::shared_ptr<PerceptionBackend> fallback,
                  FallbackConfig cfg, FallbackObserver* observer = nullptr,
                  CircuitBreaker::TimeSource now = {});

  [[nodiscard]] std::string_view name() const override { return primary_->name(); }
  Result<PerceptionOutput> Perceive(const Event& event, const PerceptionContext& ctx) override;
  Result<PerceptionOutput> Refine(const Event& event, const PerceptionContext& ctx,
                                  const std::vector<LtmHit>& ltm, const Perception& initial) override;

  [[nodiscard]] const CircuitBreaker& breaker() const { return breaker_; }
  [[nodiscard]] const FallbackConfig& config() const { return cfg_; }

 private:
  template <typename Call>
  Result<PerceptionOutput> Run(const PerceptionContext& ctx, const Call& call);

  std::shared_ptr<PerceptionBackend> primary_;
  std::shared_ptr<PerceptionBackend> fallback_;
  FallbackConfig cfg_;
  FallbackObserver* observer_;
  CircuitBreaker breaker_;
};

/// Validates `cfg` and wraps the two backends (both non-null, else
/// INVALID_ARGUMENT).
Result<std::shared_ptr<FallbackBackend>> MakeFallbackBackend(std::shared_ptr<PerceptionBackend> primary,
                                                             std::shared_ptr<PerceptionBackend> fallback,
                                                             const FallbackConfig& cfg,
                                                             FallbackObserver* observer = nullptr,
                                                             CircuitBreaker::TimeSource now = {});

}  // namespace locomem::agent
