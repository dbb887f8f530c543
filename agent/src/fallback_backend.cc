// Primary backend with a fallback and a circuit breaker (see fallback_backend.h).
#include "locomem/agent/fallback_backend.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "fallback_gate.h"

namespace locomem::agent {

Status ValidateFallbackConfig(const FallbackConfig& cfg) {
  if (cfg.backend != BackendKind::kLocal)
    return InvalidArgument("fallback.backend: '" + std::string(BackendKindName(cfg.backend)) +
                           "' is not a fallback backend (known: local)");
  if (cfg.circuit_failures < 0) return InvalidArgument("fallback.circuit_failures must not be negative");
  if (cfg.circuit_failures > 0 && cfg.circuit_open.count() <= 0)
    return InvalidArgument("fallback.circuit_open_ms must be positive when the circuit breaker is on");
  if (cfg.reserve.count() < 0) return InvalidArgument("fallback.reserve_ms must not be negative");
  return Status::Ok();
}

FallbackBackend::FallbackBackend(std::shared_ptr<PerceptionBackend> primary,
                                 std::shared_ptr<PerceptionBackend> fallback, FallbackConfig cfg,
                                 FallbackObserver* observer, CircuitBreaker::TimeSource now)
    : primary_(std::move(primary)),
      fallback_(std::move(fallback)),
      cfg_(std::move(cfg)),
      observer_(observer),
      breaker_(cfg_.circuit_failures, cfg_.circuit_open, std::move(now)) {
  WatchBreaker(breaker_, std::string(primary_->name()), observer_);
}

template <typename Call>
Result<PerceptionOutput> FallbackBackend::Run(const PerceptionContext& ctx, const Call& call) {
  const std::string primary_name(primary_->name());
  const std::string fallback_name(fallback_->name());
  std::string failure;  // why the primary did not answer
  std::string label;

  const FallbackGate gate = OpenFallbackGate(breaker_, primary_name, ctx.deadline, cfg_.reserve);
  if (!gate.skip) {
    PerceptionContext pctx = ctx;
    pctx.deadline = gate.primary_deadline;
    auto out = call(*primary_, pctx);
    Status bad = out.ok() ? ValidatePerception(out->perception) : out.status();
    if (bad.ok()) {
      breaker_.Success();
      return out;
    }
    breaker_.Failure();
    label = std::string(StatusCodeName(bad.code()));
    failure =
        primary_name + " failed" + (gate.permit.probe ? " (circuit probe)" : "") + ": " + bad.ToString();
    spdlog::warn("{}; {} answers", failure, fallback_name);
  } else {
    label = gate.label;
    failure = gate.text;
  }

  auto fb = call(*fallback_, ctx);
  if (!fb.ok()) {
    return Status(fb.status().code(),
                  fallback_name + " fallback failed too (" + failure + "): " + fb.status().message());
  }
  if (observer_) observer_->OnFallback(primary_name, fallback_name, label);
  PerceptionOutput out = std::move(fb).value();
  if (out.answered_by.empty()) out.answered_by = fallback_name;
  out.fallback_reason = failure + "; " + fallback_name + " answered";
  return out;
}

Result<PerceptionOutput> FallbackBackend::Perceive(const Event& event, const PerceptionContext& ctx) {
  return Run(ctx, [&](PerceptionBackend& b, const PerceptionContext& c) { return b.Perceive(event, c); });
}

Result<PerceptionOutput> FallbackBackend::Refine(const Event& event, const PerceptionContext& ctx,
                                                 const std::vector<LtmHit>& ltm, const Perception& initial) {
  return Run(ctx, [&](PerceptionBackend& b, const PerceptionContext& c) {
    return b.Refine(event, c, ltm, initial);
  });
}

Result<std::shared_ptr<FallbackBackend>> MakeFallbackBackend(std::shared_ptr<PerceptionBackend> primary,
                                                             std::shared_ptr<PerceptionBackend> fallback,
                                                             const FallbackConfig& cfg,
                                                             FallbackObserver* observer,
                                                             CircuitBreaker::TimeSource now) {
  LOCOMEM_RETURN_IF_ERROR(ValidateFallbackConfig(cfg));
  if (!primary || !fallback)
    return InvalidArgument("a fallback backend needs a primary and a fallback backend");
  return std::make_shared<FallbackBackend>(std::move(primary), std::move(fallback), cfg, observer,
                                           std::move(now));
}

}  // namespace locomem::agent
