#include "fusion.h"

#include <algorithm>
#include <cmath>

#include "locomem/text.h"

namespace locomem::agent::local {
namespace {

std::size_t T(FusionTerm t) {
  return static_cast<std::size_t>(t);
}

ModeDist LogOf(const ModeDist& p, double floor, double scale) {
  const ModeDist q = WithFloor(p, floor);
  ModeDist out;
  for (int i = 0; i < kModeCount; ++i) out[i] = scale * std::log(q[i]);
  return out;
}

/// Expected relative shortfall of the context probability of the modes the
/// command names: 0 when the scene has no opinion or agrees, towards 1 when
/// it rules the command's modes out.
double Discrepancy(const ModeDist& command, const ModeDist& context) {
  const double ctx_max = *std::max_element(context.begin(), context.end());
  double disc = 0.0;
  for (int i = 0; i < kModeCount; ++i) disc += command[i] * (1.0 - context[i] / ctx_max);
  return std::clamp(disc, 0.0, 1.0);
}

/// The top mode brought down to `cap`, its excess shared by the others in
/// proportion to what they hold (so more evidence for a mode never lowers it).
void CapTop(ModeDist& p, double cap) {
  const int top = ArgMax(p);
  const double max = p[top];
  if (max <= cap) return;
  const double rest = 1.0 - max;
  for (int i = 0; i < kModeCount; ++i) {
    if (i == top) continue;
    p[i] = rest > 0.0 ? p[i] * (1.0 - cap) / rest : (1.0 - cap) / (kModeCount - 1);
  }
  p[top] = cap;
}

}  // namespace

SourceOutputs UniformSources() {
  SourceOutputs s;
  s.command = s.frame_cues = s.frame_model = s.stm = s.place = s.retrieved = Uniform();
  return s;
}

void SetCommandTerms(TermMatrix& x, const SourceOutputs& s, double source_floor) {
  const double v = std::clamp(s.vagueness, 0.0, 1.0);
  const double d = std::clamp(s.discrepancy, 0.0, 1.0);
  x[T(FusionTerm::kClearCommand)] = LogOf(s.command, source_floor, (1.0 - v) * (1.0 - d));
  x[T(FusionTerm::kContestedCommand)] = LogOf(s.command, source_floor, (1.0 - v) * d);
  x[T(FusionTerm::kVagueCommand)] = LogOf(s.command, source_floor, v);
}

TermMatrix Terms(const SourceOutputs& s, double source_floor) {
  const double a = std::clamp(s.place_similarity, 0.0, 1.0);
  TermMatrix x;
  SetCommandTerms(x, s, source_floor);
  x[T(FusionTerm::kFrameCues)] = LogOf(s.frame_cues, source_floor, 1.0);
  x[T(FusionTerm::kFrameModel)] = LogOf(s.frame_model, source_floor, 1.0);
  x[T(FusionTerm::kStmPrior)] = LogOf(s.stm, source_floor, 1.0);
  x[T(FusionTerm::kWeakPlace)] = LogOf(s.place, source_floor, 1.0 - a);
  x[T(FusionTerm::kStrongPlace)] = LogOf(s.place, source_floor, a);
  x[T(FusionTerm::kRetrieved)] = LogOf(s.retrieved, source_floor, 1.0);
  return x;
}

ModeDist Logits(const TermMatrix& x, const std::array<double, kFusionTermCount>& w, bool scene_only) {
  ModeDist z{};
  z.fill(0.0);
  for (int t = 0; t < kFusionTermCount; ++t) {
    const auto term = static_cast<FusionTerm>(t);
    if (scene_only && (term == FusionTerm::kClearCommand || term == FusionTerm::kContestedCommand ||
                       term == FusionTerm::kVagueCommand || term == FusionTerm::kRetrieved)) {
      continue;
    }
    for (int m = 0; m < kModeCount; ++m)
      z[m] += w[static_cast<std::size_t>(t)] * x[static_cast<std::size_t>(t)][m];
  }
  return z;
}

ModeDist FramesLogits(const ModeDist& cues, const ModeDist& classifier, double cue_weight,
                      double classifier_weight, double source_floor) {
  SourceOutputs s = UniformSources();
  s.frame_cues = cues;
  s.frame_model = classifier;
  std::array<double, kFusionTermCount> w{};
  w[T(FusionTerm::kFrameCues)] = cue_weight;
  w[T(FusionTerm::kFrameModel)] = classifier_weight;
  return Logits(Terms(s, source_floor), w);
}

ModeDist SoftmaxAt(const ModeDist& z, double t) {
  const double mx = *std::max_element(z.begin(), z.end());
  ModeDist p;
  for (int i = 0; i < kModeCount; ++i) p[i] = std::exp((z[i] - mx) / t);
  Normalise(p);
  return p;
}

Mode LeastCostMode(const ModeDist& p, double hazard_cost) {
  // Expected cost of answering j: sum over true modes i != j of p_i * C(i, j),
  // C = hazard_cost when i is hazardous and j routine, else 1.
  double p_hazard = 0.0;
  for (int i = 0; i < kModeCount; ++i) {
    if (IsHazardous(ModeAt(i))) p_hazard += p[i];
  }
  int best = ArgMax(p);
  double best_cost = 1e300;
  for (int j = 0; j < kModeCount; ++j) {
    const bool routine = !IsHazardous(ModeAt(j));
    const double wrong = 1.0 - p[j];
    const double cost = routine ? wrong + (hazard_cost - 1.0) * p_hazard : wrong;
    // Ties keep the most probable mode.
    if (cost < best_cost - 1e-12) {
      best_cost = cost;
      best = j;
    }
  }
  return ModeAt(best);
}

double SceneDiscrepancy(const TermMatrix& x, const ModeDist& command, const FusionModel& model,
                        ModeDist* context) {
  // The scene terms do not depend on the discrepancy.
  const ModeDist ctx = SoftmaxAt(Logits(x, model.weights, /*scene_only=*/true), 1.0);
  if (context != nullptr) *context = ctx;
  return Discrepancy(command, ctx);
}

FusionResult Fuse(const SourceOutputs& sources, const FusionModel& model) {
  FusionResult r;
  // What the situation says without the words, and how far the words are
  // from it; then the command terms that discrepancy splits.
  SourceOutputs s = sources;
  TermMatrix x = Terms(s, model.source_floor);
  s.discrepancy = SceneDiscrepancy(x, s.command, model, &r.context);
  SetCommandTerms(x, s, model.source_floor);
  r.context_mode = ModeAt(ArgMax(r.context));
  r.scores.discrepancy = s.discrepancy;
  r.scores.vagueness = std::clamp(s.vagueness, 0.0, 1.0);
  const double a = std::clamp(s.place_similarity, 0.0, 1.0);
  r.place_influence =
      (1.0 - a) * model.weight(FusionTerm::kWeakPlace) + a * model.weight(FusionTerm::kStrongPlace);

  const ModeDist z = Logits(x, model.weights);
  const double temperature = model.temperature * (1.0 + model.conflict_slope * r.scores.discrepancy);
  const Mode said = ModeAt(ArgMax(s.command));
  const bool conflict = r.scores.discrepancy >= kConflictDiscrepancy && said != r.context_mode;
  r.probabilities = SoftmaxAt(z, temperature);
  // A conflict is never hidden behind a confident answer.
  if (conflict) CapTop(r.probabilities, kConflictMaxProbability);
  r.most_probable = ModeAt(ArgMax(r.probabilities));
  r.mode = LeastCostMode(r.probabilities, model.hazard_cost);
  const double p_answer = r.probabilities[ModeIndex(r.mode)];
  r.scores.confidence = std::clamp(p_answer, 0.0, 1.0);

  std::vector<std::string> why;
  if (conflict) {
    r.conflict = ModeConflict{said, r.probabilities[ModeIndex(said)], r.context_mode,
                              r.probabilities[ModeIndex(r.context_mode)]};
    why.push_back("the command says " + std::string(ModeName(said)) + " but the scene says " +
                  std::string(ModeName(r.context_mode)) + " (discrepancy " +
                  text::FormatNumber(r.scores.discrepancy, 2) + ")");
  }
  if (r.mode != r.most_probable) {
    why.push_back("prepared for the hazardous " + std::string(ModeName(r.mode)) +
                  " (p=" + text::FormatNumber(p_answer, 2) + ") rather than the more probable " +
                  std::string(ModeName(r.most_probable)));
  }
  if (p_answer < kConfirmBelowProbability) {
    why.push_back("the answer is more likely wrong than right (p=" + text::FormatNumber(p_answer, 2) + ")");
  }
  r.needs_confirmation = !why.empty();
  for (std::size_t i = 0; i < why.size(); ++i) r.confirmation_reason += (i ? "; " : "") + why[i];

  // Importance: safety criticality of what is (probably) happening.
  double p_critical = 0.0;
  for (int i = 0; i < kModeCount; ++i) {
    if (IsSafetyCritical(ModeAt(i))) p_critical += r.probabilities[i];
  }
  r.scores.importance = std::clamp(0.35 + 0.55 * p_critical, 0.0, 1.0);
  return r;
}

SourceOutputs CollectSources(const CommandEvidence& cmd, const VisualEvidence& vis,
                             const ModeDist& frame_model, const StmEvidence& stm, const PlaceEvidence& place,
                             const LtmEvidence* ltm) {
  SourceOutputs s = UniformSources();
  s.command = cmd.probabilities;
  s.vagueness = cmd.vagueness;
  s.frame_cues = vis.probabilities;
  s.frame_model = frame_model;
  s.stm = stm.probabilities;
  if (place.mass > 0.0 && !place.voters.empty()) {
    s.place = place.probabilities;
    s.place_similarity = place.voters.front().similarity;
  }
  if (ltm != nullptr && ltm->mass > 0.0) s.retrieved = ltm->probabilities;
  return s;
}

}  // namespace locomem::agent::local
