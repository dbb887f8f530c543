// The local perception backend: evidence extraction, fusion and the record.
#include "locomem/agent/local/local_backend.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis_cache.h"
#include "command_model.h"
#include "construction_phrases.h"
#include "fusion.h"
#include "memory_evidence.h"
#include "record.h"
#include "visual_features.h"
#include "visual_model.h"

namespace locomem::agent::local {
namespace {

LocalBackendConfig Sanitise(LocalBackendConfig c) {
  auto nonneg = [](double& v) {
    if (!(v >= 0.0)) v = 0.0;
  };
  nonneg(c.command_weight);
  c.vagueness_discount =
      std::clamp(std::isfinite(c.vagueness_discount) ? c.vagueness_discount : 0.0, 0.0, 1.0);
  nonneg(c.visual_weight);
  nonneg(c.stm_weight);
  nonneg(c.ltm_weight);
  nonneg(c.ltm_place_weight);
  nonneg(c.ltm_labelled_vote);
  nonneg(c.ltm_self_labelled_vote);
  nonneg(c.ltm_unlabelled_vote);
  if (!(c.place_mass_half > 0.0)) c.place_mass_half = LocalBackendConfig{}.place_mass_half;
  if (!(c.place_floor >= -1.0 && c.place_floor < 1.0)) c.place_floor = LocalBackendConfig{}.place_floor;
  if (!(c.place_span > 0.0)) c.place_span = LocalBackendConfig{}.place_span;
  if (!(c.place_kernel > 0.0)) c.place_kernel = LocalBackendConfig{}.place_kernel;
  c.place_voters = std::clamp(c.place_voters, 1, 50);
  if (!(c.ltm_min_similarity >= 0.0)) c.ltm_min_similarity = 0.0;
  if (!(c.ltm_text_floor >= 0.0 && c.ltm_text_floor < 1.0))
    c.ltm_text_floor = LocalBackendConfig{}.ltm_text_floor;
  if (!(c.ltm_image_floor >= 0.0 && c.ltm_image_floor < 1.0))
    c.ltm_image_floor = LocalBackendConfig{}.ltm_image_floor;
  if (!(c.temperature > 0.0)) c.temperature = 1.0;
  if (!(c.source_floor > 0.0)) c.source_floor = 1e-3;
  c.source_floor = std::min(c.source_floor, 0.9);
  c.analysis_side = std::clamp(c.analysis_side, 32, 512);
  return c;
}

CommandLexicon::Options LexiconOptions(const LocalBackendConfig& c) {
  CommandLexicon::Options o;
  if (c.command_phrases.empty()) return o;
  auto phrases = ParsePhrases(c.command_phrases);
  if (phrases.ok()) {
    o.site_phrases = std::move(*phrases);
  } else {
    spdlog::warn("local backend: site command phrases ignored: {}", phrases.status().message());
  }
  return o;
}

class LocalBackend final : public PerceptionBackend {
 public:
  explicit LocalBackend(const LocalBackendConfig& cfg)
      : cfg_(Sanitise(cfg)), commands_(LexiconOptions(cfg_), cfg_.rules) {}

  [[nodiscard]] std::string_view name() const override { return "local"; }

  Result<PerceptionOutput> Perceive(const Event& event, const PerceptionContext& ctx) override {
    return Run(event, ctx, nullptr, 0.0);
  }

  Result<PerceptionOutput> Refine(const Event& event, const PerceptionContext& ctx,
                                  const std::vector<LtmHit>& ltm, const Perception& initial) override {
    // The local evidence is recomputed (it is cheap and deterministic) so the
    // explanation can name every cue; the LTM vote is added on top.
    return Run(event, ctx, &ltm, initial.scores.discrepancy);
  }

 private:
  Result<PerceptionOutput> Run(const Event& event, const PerceptionContext& ctx,
                               const std::vector<LtmHit>* hits, double discrepancy) {
    if (ctx.deadline && std::chrono::steady_clock::now() > *ctx.deadline) {
      return DeadlineExceeded("local perception: the request deadline had already passed");
    }
    CommandEvidence cmd = commands_.Understand(event.command);
    // A poorly heard command counts less against the frames and memory.
    cmd.vagueness = HeardVagueness(cmd.vagueness, event.heard);
    VisualFeatures feats;
    if (cfg_.use_visual) {
      feats = analyses_.FindOrAnalyse(event.event_id, event.frames, cfg_.analysis_side,
                                      [&] { return AnalyseFrames(event.frames, cfg_.analysis_side); });
    }
    const VisualEvidence vis = InterpretVisual(feats, cfg_.rules);
    const StmEvidence stm = StmPrior(ctx.stm, cfg_.rules);
    const PlaceEvidence place = PlaceVote(ctx.place_memories, PlaceConfig());
    LtmEvidence ltm;
    if (hits != nullptr) {
      LtmVoteConfig vote;
      vote.trust = Trust();
      vote.min_similarity = cfg_.ltm_min_similarity;
      vote.text_floor = cfg_.ltm_text_floor;
      vote.image_floor = cfg_.ltm_image_floor;
      // Blend text and image like retrieval does, by the event's discrepancy.
      vote.discrepancy = discrepancy;
      ltm = LtmVote(*hits, vote);
    }
    const FusionResult fused = Fuse(cmd, vis, stm, &place, hits ? &ltm : nullptr, cfg_);
    EvidenceBundle b{event.command, &cmd, &feats, &vis, &stm, &place, hits ? &ltm : nullptr, &fused};
    PerceptionOutput out;
    out.perception = BuildPerception(b);
    LOCOMEM_RETURN_IF_ERROR(
        ValidatePerception(out.perception).WithContext("local backend produced an invalid record"));
    return out;
  }

  [[nodiscard]] MemoryTrust Trust() const {
    MemoryTrust t;
    t.labelled = cfg_.ltm_labelled_vote;
    t.self_labelled = cfg_.ltm_self_labelled_vote;
    t.prediction = cfg_.ltm_unlabelled_vote;
    return t;
  }
  [[nodiscard]] PlaceVoteConfig PlaceConfig() const {
    PlaceVoteConfig c;
    c.trust = Trust();
    c.floor = cfg_.place_floor;
    c.span = cfg_.place_span;
    c.kernel = cfg_.place_kernel;
    c.max_voters = cfg_.place_voters;
    return c;
  }

  const LocalBackendConfig cfg_;
  /// Reads the commands; holds the WordNet word cache.
  const CommandModel commands_;
  /// Perceive's analysis, reused by Refine of the same event.
  AnalysisCache analyses_;
};

}  // namespace

Status CheckCommandPhrases(std::string_view text) {
  return ParsePhrases(text).status();
}

std::shared_ptr<PerceptionBackend> MakeLocalBackend(const LocalBackendConfig& cfg) {
  return std::make_shared<LocalBackend>(cfg);
}

}  // namespace locomem::agent::local
