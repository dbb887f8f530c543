// The pure formulas of docs/METHOD.md (LTM); LtmStore only orchestrates them.
#include <algorithm>
#include <cmath>
#include <string>

#include "locomem/memory/ltm_config.h"
#include "locomem/modes.h"

namespace locomem::memory {
namespace {

constexpr double kSecondsPerDay = 86400.0;

bool Finite(double x) {
  return std::isfinite(x);
}
bool Unit(double x) {
  return Finite(x) && x >= 0.0 && x <= 1.0;
}

}  // namespace

Status ValidateLtmConfig(const LtmConfig& c) {
  if (c.default_top_k < 1) return InvalidArgument("ltm default_top_k must be >= 1");
  if (c.max_top_k < c.default_top_k) return InvalidArgument("ltm max_top_k must be >= default_top_k");
  if (c.candidate_multiplier < 1) return InvalidArgument("ltm candidate_multiplier must be >= 1");
  if (c.frame_rerank_pool < 1 || c.frame_rerank_pool > 10000)
    return InvalidArgument("ltm frame_rerank_pool must be in [1, 10000]");
  for (double w : {c.weight_similarity, c.weight_importance, c.weight_confidence, c.penalty_discrepancy,
                   c.penalty_vagueness, c.penalty_safety_factor}) {
    if (!Finite(w)) return InvalidArgument("ltm weights must be finite numbers");
  }
  if (c.reinforce_after_accesses < 0) return InvalidArgument("ltm reinforce_after_accesses must be >= 0");
  if (!Finite(c.reinforce_factor) || c.reinforce_factor <= 0 || !Finite(c.reinforce_safety_factor) ||
      c.reinforce_safety_factor <= 0) {
    return InvalidArgument("ltm reinforce factors must be positive");
  }
  if (!(c.max_importance > 0.0) || !Finite(c.max_importance))
    return InvalidArgument("ltm max_importance must be > 0");
  if (!Finite(c.decay_rate_safety) || c.decay_rate_safety < 0 || !Finite(c.decay_rate_routine) ||
      c.decay_rate_routine < 0) {
    return InvalidArgument("ltm decay rates must be >= 0");
  }
  if (!Unit(c.floor_safety) || !Unit(c.floor_routine)) return InvalidArgument("ltm floors must be in [0, 1]");
  if (!Finite(c.prune_below) || c.prune_below < 0) return InvalidArgument("ltm prune_below must be >= 0");
  if (c.hnsw.m < 2 || c.hnsw.ef_construction < 1 || c.hnsw.ef_search < 1) {
    return InvalidArgument("ltm hnsw parameters: m >= 2, ef_construction >= 1, ef_search >= 1");
  }
  if (c.busy_timeout_ms < 0) return InvalidArgument("ltm busy_timeout_ms must be >= 0");
  if (c.build_threads < 0) return InvalidArgument("ltm build_threads must be >= 0");
  if (c.store == StoreKind::kPostgres && c.postgres.dsn.empty())
    return InvalidArgument("ltm store is postgres but no DSN is set (ltm.postgres.dsn or LOCOMEM_PG_DSN)");
  if (c.postgres.connect_timeout_seconds < 1)
    return InvalidArgument("ltm postgres connect_timeout_seconds must be >= 1");
  return Status::Ok();
}

const char* StoreKindName(StoreKind kind) {
  return kind == StoreKind::kPostgres ? "postgres" : "sqlite";
}

LtmCategory CategoryOf(Mode mode) {
  return IsSafetyCritical(mode) ? LtmCategory::kSafetyCritical : LtmCategory::kRoutine;
}

double Penalty(const LtmConfig& c, const Scores& stored, LtmCategory category) {
  const double p = c.penalty_discrepancy * stored.discrepancy + c.penalty_vagueness * stored.vagueness;
  return category == LtmCategory::kSafetyCritical ? p * c.penalty_safety_factor : p;
}

double BlendSimilarity(double text_similarity, double image_similarity, double discrepancy) {
  return (1.0 - discrepancy) * text_similarity + discrepancy * image_similarity;
}

double Composite(const LtmConfig& c, double similarity, double importance, double confidence,
                 double penalty) {
  return c.weight_similarity * similarity + c.weight_importance * importance +
         c.weight_confidence * confidence - penalty;
}

double DecayedImportance(const LtmConfig& c, LtmCategory category, double base, double last_reinforced,
                         double as_of) {
  const bool safety = category == LtmCategory::kSafetyCritical;
  const double rate = safety ? c.decay_rate_safety : c.decay_rate_routine;
  const double floor = safety ? c.floor_safety : c.floor_routine;
  const double days = std::max(0.0, as_of - last_reinforced) / kSecondsPerDay;
  return std::max(floor, base * std::exp(-rate * days));
}

double ReinforcedImportance(const LtmConfig& c, LtmCategory category, double current) {
  double boosted = current * c.reinforce_factor;
  if (category == LtmCategory::kSafetyCritical) boosted *= c.reinforce_safety_factor;
  return std::min(c.max_importance, boosted);
}

bool ShouldReinforce(const LtmConfig& c, std::int64_t access_count_after) {
  return access_count_after > c.reinforce_after_accesses;
}

bool ShouldPrune(const LtmConfig& c, LtmCategory category, double importance) {
  return category == LtmCategory::kRoutine && importance < c.prune_below;
}

}  // namespace locomem::memory
