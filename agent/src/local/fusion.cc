#include "fusion.h"

#include <algorithm>
#include <cmath>

namespace locomem::agent::local {
namespace {

void AddLog(ModeDist& acc, const ModeDist& p, double weight, double floor) {
  if (weight <= 0.0) return;
  const ModeDist q = WithFloor(p, floor);
  for (int i = 0; i < kModeCount; ++i) acc[i] += weight * std::log(q[i]);
}

ModeDist Softmax(const ModeDist& logits, double temperature) {
  const double mx = *std::max_element(logits.begin(), logits.end());
  ModeDist p;
  for (int i = 0; i < kModeCount; ++i) p[i] = std::exp((logits[i] - mx) / temperature);
  Normalise(p);
  return p;
}

}  // namespace

FusionResult Fuse(const CommandEvidence& cmd, const VisualEvidence& vis, const StmEvidence& stm,
                  const PlaceEvidence* place, const LtmEvidence* ltm, const LocalBackendConfig& cfg) {
  FusionResult r;
  const double eps = cfg.source_floor;
  const double wv = cfg.use_visual ? cfg.visual_weight : 0.0;
  const double ws = stm.available ? cfg.stm_weight : 0.0;

  // Situation without the command: frames and recent history.
  ModeDist ctx{};
  ctx.fill(0.0);
  AddLog(ctx, vis.probabilities, wv, eps);
  AddLog(ctx, stm.probabilities, ws, eps);
  if (place != nullptr && place->mass > 0.0) {
    // Frames like those of past events at this site: learned visual
    // evidence, as strong as the match is close and the voters trusted.
    r.place_influence =
        cfg.ltm_place_weight * place->strength * place->mass / (place->mass + cfg.place_mass_half);
    AddLog(ctx, place->probabilities, r.place_influence, eps);
  }
  r.context = Softmax(ctx, 1.0);
  r.context_mode = ModeAt(ArgMax(r.context));

  ModeDist all = ctx;
  // A vague command is weaker evidence than a specific one.
  AddLog(all, cmd.probabilities, cfg.command_weight * (1.0 - cfg.vagueness_discount * cmd.vagueness), eps);
  if (ltm != nullptr && ltm->mass > 0.0) {
    // The vote counts in proportion to how much (and how similar) memory there is.
    r.ltm_influence = cfg.ltm_weight * ltm->mass / (ltm->mass + 0.3);
    AddLog(all, ltm->probabilities, r.ltm_influence, eps);
  }
  r.probabilities = Softmax(all, std::max(1e-3, cfg.temperature));
  const int top = ArgMax(r.probabilities);
  r.mode = ModeAt(top);

  // Discrepancy: how implausible the command's reading is given the frames
  // and history: expected relative shortfall of the context probability of
  // the modes the command names. A flat context gives 0.
  const double ctx_max = *std::max_element(r.context.begin(), r.context.end());
  double disc = 0.0;
  for (int i = 0; i < kModeCount; ++i) disc += cmd.probabilities[i] * (1.0 - r.context[i] / ctx_max);
  r.scores.discrepancy = std::clamp(disc, 0.0, 1.0);
  r.scores.vagueness = std::clamp(cmd.vagueness, 0.0, 1.0);
  r.scores.confidence = std::clamp(r.probabilities[top], 0.0, 1.0);
  // Importance: safety criticality of what is (probably) happening.
  double p_critical = 0.0;
  for (int i = 0; i < kModeCount; ++i) {
    if (IsSafetyCritical(ModeAt(i))) p_critical += r.probabilities[i];
  }
  r.scores.importance = std::clamp(0.35 + 0.55 * p_critical, 0.0, 1.0);
  return r;
}

}  // namespace locomem::agent::local
