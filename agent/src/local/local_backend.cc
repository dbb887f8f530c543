// The local perception backend: evidence extraction, fusion and the record.
#include "locomem/agent/local/local_backend.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis_cache.h"
#include "backend_parts.h"
#include "command_model.h"
#include "construction_phrases.h"
#include "fusion.h"
#include "locomem/agent/place_descriptor.h"
#include "memory_evidence.h"
#include "record.h"
#include "visual_features.h"
#include "visual_model.h"

namespace locomem::agent::local {

LocalBackendConfig SanitiseLocalConfig(LocalBackendConfig c) {
  auto nonneg = [](double& v) {
    if (!(v >= 0.0)) v = 0.0;
  };
  nonneg(c.ltm_labelled_vote);
  nonneg(c.ltm_self_labelled_vote);
  nonneg(c.ltm_unlabelled_vote);
  if (!(c.place_floor >= -1.0 && c.place_floor < 1.0)) c.place_floor = LocalBackendConfig{}.place_floor;
  if (!(c.place_span > 0.0)) c.place_span = LocalBackendConfig{}.place_span;
  if (!(c.place_kernel > 0.0)) c.place_kernel = LocalBackendConfig{}.place_kernel;
  c.place_voters = std::clamp(c.place_voters, 1, 50);
  if (!(c.ltm_min_similarity >= 0.0)) c.ltm_min_similarity = 0.0;
  if (!(c.ltm_text_floor >= 0.0 && c.ltm_text_floor < 1.0))
    c.ltm_text_floor = LocalBackendConfig{}.ltm_text_floor;
  if (!(c.ltm_image_floor >= 0.0 && c.ltm_image_floor < 1.0))
    c.ltm_image_floor = LocalBackendConfig{}.ltm_image_floor;
  c.analysis_side = std::clamp(c.analysis_side, 32, 512);
  return c;
}

CommandLexicon::Options LexiconOptionsOf(const LocalBackendConfig& c) {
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

namespace {

class LocalBackend final : public PerceptionBackend {
 public:
  explicit LocalBackend(const LocalBackendConfig& cfg)
      : cfg_(SanitiseLocalConfig(cfg)),
        cold_model_(cfg_.fusion_model ? *cfg_.fusion_model : ColdDefaultFusionModel()),
        commands_(LexiconOptionsOf(cfg_), cfg_.rules) {}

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
    const PlaceEvidence place = PlaceVote(ctx.place_memories, PlaceVoteConfigOf(cfg_));
    LtmEvidence ltm;
    // Blend text and image like retrieval does, by the event's discrepancy.
    if (hits != nullptr) ltm = LtmVote(*hits, LtmVoteConfigOf(cfg_, discrepancy));
    const FusionModel& model = ctx.fusion_model ? *ctx.fusion_model : cold_model_;
    ModeDist frame_model = Uniform();
    if (cfg_.use_visual && !model.frames.empty() && !event.frames.frames[0].empty()) {
      frame_model = model.frames.Classify(
          PoolFrameSet(ctx.frame_set.empty() ? DescribeFrameSet(event.frames) : ctx.frame_set));
    }
    const SourceOutputs sources = CollectSources(cmd, vis, frame_model, stm, place, hits ? &ltm : nullptr);
    const FusionResult fused = Fuse(sources, model);
    EvidenceBundle b{event.command,         &cmd,   &feats, &vis, &frame_model, &stm, &place,
                     hits ? &ltm : nullptr, &fused, &model};
    PerceptionOutput out;
    out.perception = BuildPerception(b);
    out.evidence = EvidenceOf(sources, fused, hits != nullptr);
    out.model_id = "local";
    out.calibration_model_id = model.id;
    LOCOMEM_RETURN_IF_ERROR(
        ValidatePerception(out.perception).WithContext("local backend produced an invalid record"));
    return out;
  }

  const LocalBackendConfig cfg_;
  /// Where the namespace has no site model: the configured file, else the built-in default.
  const FusionModel cold_model_;
  /// Reads the commands; holds the WordNet word cache.
  const CommandModel commands_;
  /// Perceive's analysis, reused by Refine of the same event.
  AnalysisCache analyses_;
};

}  // namespace

std::vector<memory::SourceDistribution> EvidenceOf(const SourceOutputs& s, const FusionResult& fused,
                                                   bool refined) {
  using memory::EvidenceSource;
  std::vector<memory::SourceDistribution> out{{EvidenceSource::kCommand, s.command},
                                              {EvidenceSource::kFrameCues, s.frame_cues},
                                              {EvidenceSource::kFrameModel, s.frame_model},
                                              {EvidenceSource::kStmPrior, s.stm},
                                              {EvidenceSource::kPlaceMemory, s.place}};
  // The retrieved vote exists only in a refinement.
  if (refined) out.push_back({EvidenceSource::kRetrieved, s.retrieved});
  out.push_back({EvidenceSource::kFused, fused.probabilities});
  return out;
}

Status CheckCommandPhrases(std::string_view text) {
  return ParsePhrases(text).status();
}

std::shared_ptr<PerceptionBackend> MakeLocalBackend(const LocalBackendConfig& cfg) {
  return std::make_shared<LocalBackend>(cfg);
}

}  // namespace locomem::agent::local
