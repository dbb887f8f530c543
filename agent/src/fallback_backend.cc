// Primary backend with a fallback and a circuit breaker (see fallback_backend.h).
#include "locomem/agent/fallback_backend.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <optional>
#include <utility>

namespace locomem::agent {
namespace {

using Clock = std::chrono::steady_clock;

std::string Seconds(Clock::duration d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f s", std::chrono::duration<double>(d).count());
  return buf;
}

std::string Millis(Clock::duration d) {
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms";
}

/// Why the primary was not called, or nothing when it may be.
struct Skip {
  std::string label;
  std::string text;
};

}  // namespace

Status ValidateFallbackConfig(const FallbackConfig& cfg) {
  if (cfg.backend != "local")
    return InvalidArgument("fallback.backend: '" + cfg.backend +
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
  if (observer_) {
    const std::string name(primary_->name());
    breaker_.SetListener([this, name](BreakerState s) {
      spdlog::warn("{} circuit breaker: {}", name, BreakerStateName(s));
      observer_->OnBreakerState(name, s);
    });
  } else {
    const std::string name(primary_->name());
    breaker_.SetListener(
        [name](BreakerState s) { spdlog::warn("{} circuit breaker: {}", name, BreakerStateName(s)); });
  }
}

template <typename Call>
Result<PerceptionOutput> FallbackBackend::Run(const PerceptionContext& ctx, const Call& call) {
  const std::string primary_name(primary_->name());
  const std::string fallback_name(fallback_->name());
  std::optional<Skip> skip;
  std::string failure;  // the primary's error, when it was called and failed
  std::string label;

  // Time left for the primary: the deadline minus what the fallback needs.
  PerceptionContext pctx = ctx;
  if (ctx.deadline) {
    const auto now = Clock::now();
    const Deadline primary_deadline = *ctx.deadline - cfg_.reserve;
    if (now >= primary_deadline) {
      skip = Skip{"deadline", primary_name + " skipped: " + Millis(*ctx.deadline - now) +
                                  " left before the deadline, not more than the " + Millis(cfg_.reserve) +
                                  " kept for the fallback"};
    }
    pctx.deadline = primary_deadline;
  }

  CircuitBreaker::Permit permit;
  if (!skip) {
    permit = breaker_.Acquire();
    if (!permit.allowed) {
      if (permit.state == BreakerState::kOpen) {
        skip = Skip{"circuit_open", primary_name + " skipped: circuit open for another " +
                                        Seconds(permit.open_until - Clock::now()) + " after " +
                                        std::to_string(breaker_.consecutive_failures()) +
                                        " consecutive failure(s)"};
      } else {
        skip = Skip{"circuit_half_open",
                    primary_name + " skipped: circuit half-open, a probe call to it is in flight"};
      }
    }
  }

  if (!skip) {
    auto out = call(*primary_, pctx);
    Status bad = out.ok() ? ValidatePerception(out->perception) : out.status();
    if (bad.ok()) {
      breaker_.Success();
      return out;
    }
    breaker_.Failure();
    label = std::string(StatusCodeName(bad.code()));
    failure = primary_name + " failed" + (permit.probe ? " (circuit probe)" : "") + ": " + bad.ToString();
    spdlog::warn("{}; {} answers", failure, fallback_name);
  } else {
    label = skip->label;
    failure = skip->text;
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
