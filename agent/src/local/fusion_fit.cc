// Fitting the fusion model: out-of-fold source outputs, weights, nested
// calibration (see fusion_fit.h for the procedure).
#include "locomem/agent/local/fusion_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "backend_parts.h"
#include "command_model.h"
#include "frame_fit.h"
#include "fusion.h"
#include "fusion_solver.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/place_descriptor.h"
#include "locomem/calibration_metrics.h"
#include "memory_evidence.h"
#include "place_recall.h"
#include "visual_features.h"
#include "visual_model.h"

namespace locomem::agent::local {
namespace {

/// Namespace and session of the walk's events in the scratch memories.
constexpr const char* kFitNamespace = "fit";

/// `r`, its error (if any) prefixed with `what`.
template <typename T>
Result<T> Within(Result<T> r, const std::string& what) {
  if (!r.ok()) return r.status().WithContext(what);
  return r;
}

/// One event of the walk with what does not depend on memory.
struct WalkItem {
  LabelledEvent label;
  std::vector<float> text_emb, image_emb, frame_set, pooled;
  CommandEvidence command;
  VisualEvidence visual;
  Perception cold;  ///< the prior model's answer without memory (stored scores)
};

/// Neutral prior: every source counts as given.
FusionModel NeutralModel() {
  FusionModel m;
  m.id = "neutral";
  m.weights.fill(1.0);
  return m;
}

StmContext StmFromLabels(const std::vector<WalkItem>& walk, std::size_t i, double window) {
  StmContext stm;
  const double now = walk[i].label.timestamp;
  for (std::size_t j = i; j-- > 0;) {
    const double t = walk[j].label.timestamp;
    if (now - t > window) break;
    StmEntry e;
    e.event_id = walk[j].label.id;
    e.timestamp = t;
    e.mode = walk[j].label.mode;
    e.command = walk[j].label.command;
    stm.entries.push_back(std::move(e));  // newest first
  }
  return stm;
}

Result<std::vector<WalkItem>> PrepareWalk(const std::string& dir, TextEmbedder& text, ImageEmbedder& image,
                                          const LocalBackendConfig& cfg, PerceptionBackend& cold_backend,
                                          const FitProgress& progress) {
  LOCOMEM_ASSIGN_OR_RETURN(std::vector<LabelledEvent> labels, LoadLabelledWalk(dir));
  const CommandModel commands(LexiconOptionsOf(cfg), cfg.rules);
  std::vector<WalkItem> walk;
  walk.reserve(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const LabelledEvent& le = labels[i];
    LOCOMEM_ASSIGN_OR_RETURN(Event ev, Within(LoadEvent(le, kFitNamespace), "event " + le.id));
    WalkItem w;
    w.label = le;
    LOCOMEM_ASSIGN_OR_RETURN(w.text_emb, Within(text.Embed(le.command), "embedding the command of " + le.id));
    w.frame_set = DescribeFrameSet(ev.frames);
    LOCOMEM_ASSIGN_OR_RETURN(w.image_emb, Within(image.EmbedDescribed(ev.frames, w.frame_set),
                                                 "embedding the frames of " + le.id));
    w.pooled = PoolFrameSet(w.frame_set);
    w.command = commands.Understand(le.command);
    const VisualFeatures feats =
        cfg.use_visual ? AnalyseFrames(ev.frames, cfg.analysis_side) : VisualFeatures{};
    w.visual = InterpretVisual(feats, cfg.rules);
    LOCOMEM_ASSIGN_OR_RETURN(auto out,
                             Within(cold_backend.Perceive(ev, PerceptionContext{}), "perceiving " + le.id));
    w.cold = std::move(out.perception);
    walk.push_back(std::move(w));
    if (progress && (i + 1) % 16 == 0)
      progress(static_cast<int>(i + 1), static_cast<int>(labels.size()), "read");
  }
  return walk;
}

/// The sample's discrepancy (and so its command terms) under `model`'s scene weights.
void SetDiscrepancy(FitSample& f, const FusionModel& model) {
  f.terms = Terms(f.sources, model.source_floor);
  f.discrepancy = SceneDiscrepancy(f.terms, f.sources.command, model);
  f.sources.discrepancy = f.discrepancy;
  SetCommandTerms(f.terms, f.sources, model.source_floor);
}

/// The two samples of one event (first answer, and refinement with the
/// retrieved vote), each weighing half.
Status ScoreBlock(const std::vector<WalkItem>& walk, std::size_t begin, std::size_t end,
                  memory::MemoryBackend& mem, const FrameFold& frames, const LocalBackendConfig& cfg,
                  const FusionModel& prior, const FusionFitOptions& opts, std::vector<FitSample>& out) {
  for (std::size_t i = begin; i < end; ++i) {
    const WalkItem& w = walk[i];
    const double t = w.label.timestamp;
    auto places = mem.QueryLtm(
        PlaceRecallQuery(kFitNamespace, w.text_emb, w.image_emb, w.frame_set, t, opts.place_top_k));
    if (!places.ok()) return places.status().WithContext("place recall for " + w.label.id);
    KeepBestPlaces(*places, opts.place_top_k);
    const PlaceEvidence place = PlaceVote(*places, PlaceVoteConfigOf(cfg));
    const StmEvidence stm = StmPrior(StmFromLabels(walk, i, opts.stm_window_seconds), cfg.rules);
    SourceOutputs s = CollectSources(w.command, w.visual, frames.Classify(i), stm, place, nullptr);
    const FusionResult first = Fuse(s, prior);

    auto hits =
        mem.QueryLtm(RetrievalQuery(kFitNamespace, w.text_emb, w.image_emb, w.frame_set,
                                    first.scores.discrepancy, opts.ltm_top_k, t, /*reinforce=*/false));
    if (!hits.ok()) return hits.status().WithContext("retrieval for " + w.label.id);
    const LtmEvidence ltm = LtmVote(*hits, LtmVoteConfigOf(cfg, first.scores.discrepancy));
    SourceOutputs refined = s;
    if (ltm.mass > 0.0) refined.retrieved = ltm.probabilities;

    for (const SourceOutputs* src : {&s, &refined}) {
      FitSample f;
      f.sources = *src;
      f.label = ModeIndex(w.label.mode);
      SetDiscrepancy(f, prior);
      f.weight = 0.5;
      f.event = i;
      out.push_back(std::move(f));
    }
  }
  return Status::Ok();
}

std::size_t BlockBegin(std::size_t n, int folds, int k) {
  return n * static_cast<std::size_t>(k) / static_cast<std::size_t>(folds);
}

}  // namespace

Result<FusionModel> FitFusionModel(const std::string& dir, const ScratchMemoryFactory& scratch,
                                   TextEmbedder& text, ImageEmbedder& image,
                                   const LocalBackendConfig& backend_cfg, const FusionFitOptions& opts,
                                   const FitProgress& progress) {
  if (opts.folds < 2) return InvalidArgument("fusion fit: folds must be at least 2");
  if (!(opts.l2 >= 0.0)) return InvalidArgument("fusion fit: l2 must be >= 0");
  const FusionModel prior = opts.prior ? *opts.prior : NeutralModel();
  LocalBackendConfig cfg = SanitiseLocalConfig(backend_cfg);
  cfg.fusion_model = std::make_shared<const FusionModel>(prior);
  const auto cold_backend = MakeLocalBackend(cfg);
  LOCOMEM_ASSIGN_OR_RETURN(std::vector<WalkItem> walk,
                           PrepareWalk(dir, text, image, cfg, *cold_backend, progress));
  const std::size_t n = walk.size();
  if (n < kMinFitEvents) {
    return FailedPrecondition("fusion fit: the walk has " + std::to_string(n) + " events; at least " +
                              std::to_string(kMinFitEvents) + " are needed");
  }
  // A short walk gets fewer blocks: at least two events each.
  const int folds = std::min(opts.folds, static_cast<int>(n / 2));
  std::vector<int> labels(n);
  std::vector<std::vector<float>> pooled(n);
  std::vector<int> block_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    labels[i] = ModeIndex(walk[i].label.mode);
    pooled[i] = walk[i].pooled;
  }
  for (int k = 0; k < folds; ++k) {
    for (std::size_t i = BlockBegin(n, folds, k); i < BlockBegin(n, folds, k + 1); ++i) block_of[i] = k;
  }
  if (std::count(labels.begin(), labels.end(), labels.front()) == static_cast<long>(n)) {
    return FailedPrecondition("fusion fit: the walk has a single mode; at least two are needed");
  }
  // The frame classifier out of fold (its scale chosen on these predictions).
  const FrameFold frames =
      opts.fit_frame_classifier && cfg.use_visual ? FitFrameFolds(pooled, labels, block_of) : FrameFold{};

  std::vector<FitSample> samples;
  ImportOptions io;
  io.ns = kFitNamespace;
  io.session_id = kFitNamespace;
  for (int k = 0; k < folds; ++k) {
    const std::size_t begin = BlockBegin(n, folds, k);
    const std::size_t end = BlockBegin(n, folds, k + 1);
    LOCOMEM_ASSIGN_OR_RETURN(auto mem, scratch());
    std::vector<LtmEvent> others;
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= begin && i < end) continue;
      others.push_back(LabelledLtmEvent(walk[i].label, walk[i].text_emb, walk[i].image_emb, walk[i].frame_set,
                                        walk[i].cold, io));
    }
    LOCOMEM_RETURN_IF_ERROR(mem->AddLtmEvents(others).status().WithContext("fusion fit scratch memory"));
    LOCOMEM_RETURN_IF_ERROR(ScoreBlock(walk, begin, end, *mem, frames, cfg, prior, opts, samples));
    if (progress) progress(k + 1, folds, "fold");
  }

  FusionModel model = prior;
  model.id = opts.id;
  model.description = opts.description;
  model.weights = FitWeights(samples, prior.weights, opts.l2);
  // The discrepancy splits the command terms and depends on the scene
  // weights: once more with the discrepancy the fitted scene weights give.
  for (FitSample& f : samples) SetDiscrepancy(f, model);
  model.weights = FitWeights(samples, prior.weights, opts.l2);

  // Nested: weights without each block, the block's logits, then the temperature.
  std::vector<ModeDist> logits;
  std::vector<int> y;
  std::vector<double> disc;
  std::vector<Weights> fold_weights(static_cast<std::size_t>(folds));
  for (int k = 0; k < folds; ++k) {
    std::vector<FitSample> train;
    for (const FitSample& s : samples) {
      if (block_of[s.event] != k) train.push_back(s);
    }
    fold_weights[static_cast<std::size_t>(k)] = FitWeights(train, prior.weights, opts.l2);
  }
  for (const FitSample& s : samples) {
    logits.push_back(Logits(s.terms, fold_weights[static_cast<std::size_t>(block_of[s.event])]));
    y.push_back(s.label);
    disc.push_back(s.discrepancy);
  }
  const TemperatureFit tf = FitTemperature(logits, y, disc);
  model.temperature = tf.temperature;
  model.conflict_slope = tf.conflict_slope;
  if (!frames.empty()) model.frames = FitFrameClassifier(pooled, labels, frames.scale);

  FusionFitReport report;
  report.events = static_cast<int>(n);
  report.folds = folds;
  report.l2 = opts.l2;
  std::vector<ModeDist> probs;
  std::vector<int> first_labels;
  std::vector<double> conf;
  std::vector<bool> correct;
  for (std::size_t e = 0; e < samples.size(); e += 2) {  // first answers only
    const FitSample& s = samples[e];
    FusionModel nested = model;
    nested.weights = fold_weights[static_cast<std::size_t>(block_of[s.event])];
    const FusionResult r = Fuse(s.sources, nested);
    probs.push_back(r.probabilities);
    first_labels.push_back(s.label);
    conf.push_back(r.scores.confidence);
    correct.push_back(ModeIndex(r.mode) == s.label);
  }
  report.oof_accuracy = static_cast<double>(std::count(correct.begin(), correct.end(), true)) /
                        static_cast<double>(correct.size());
  report.oof_log_loss = LogLoss(probs, first_labels);
  report.oof_ece = ExpectedCalibrationError(conf, correct);
  report.oof_brier = BrierScore(conf, correct);
  FrameFigures(
      walk.size(), labels,
      [&](std::size_t i) {
        SourceOutputs s = UniformSources();
        s.frame_cues = walk[i].visual.probabilities;
        s.frame_model = frames.Classify(i);
        return s;
      },
      model, report);
  for (const WalkItem& w : walk) CountCues(w.visual, w.label.mode, report);
  model.report = report;
  return model;
}

Result<StoredFusionModel> FitAndStoreFusionModel(const std::string& dir, memory::MemoryBackend& memory,
                                                 const std::string& ns, const ScratchMemoryFactory& scratch,
                                                 TextEmbedder& text, ImageEmbedder& image,
                                                 const LocalBackendConfig& backend, FusionFitOptions options,
                                                 const FitProgress& progress) {
  if (!options.prior) {
    options.prior = backend.fusion_model ? backend.fusion_model
                                         : std::make_shared<const FusionModel>(ColdDefaultFusionModel());
  }
  if (options.description.empty()) options.description = "fitted on the labelled walk " + dir;
  LOCOMEM_ASSIGN_OR_RETURN(FusionModel model,
                           FitFusionModel(dir, scratch, text, image, backend, options, progress));
  StoredModel record;
  record.ns = ns;
  record.kind = ModelKind::kFusion;
  record.body = model.ToJson();
  record.description = options.description;
  auto stored = memory.PutModel(record);
  if (!stored.ok()) return stored.status().WithContext("storing the fusion model of namespace '" + ns + "'");
  model.id = stored->id;
  return StoredFusionModel{std::move(model), std::move(stored).value()};
}

std::string FitReportText(const FusionModel& m) {
  std::string out;
  char buf[200];
  out += "fusion model " + m.id + (m.description.empty() ? "" : " (" + m.description + ")") + "\n";
  out += "weights:\n";
  for (int t = 0; t < kFusionTermCount; ++t) {
    std::snprintf(buf, sizeof buf, "  %-14s %.3f\n",
                  std::string(FusionTermName(static_cast<FusionTerm>(t))).c_str(),
                  m.weights[static_cast<std::size_t>(t)]);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "temperature %.3f x (1 + %.2f x discrepancy); hazard cost %.1f\n",
                m.temperature, m.conflict_slope, m.hazard_cost);
  out += buf;
  out += m.frames.empty() ? "frame classifier: none\n"
                          : "frame classifier: centroids of the walk's modes, scale " +
                                std::to_string(m.frames.scale).substr(0, 6) + "\n";
  if (!m.report) return out;
  const FusionFitReport& r = *m.report;
  std::snprintf(
      buf, sizeof buf,
      "out of fold (%d events, %d folds, l2 %.1f): accuracy %.3f, log-loss %.3f, ECE %.3f, Brier %.3f\n",
      r.events, r.folds, r.l2, r.oof_accuracy, r.oof_log_loss, r.oof_ece, r.oof_brier);
  out += buf;
  std::snprintf(buf, sizeof buf, "frames alone, out of fold: accuracy %.3f; per mode:", r.frames_accuracy);
  out += buf;
  for (int i = 0; i < kModeCount; ++i) {
    const double a = r.frames_accuracy_per_mode[static_cast<std::size_t>(i)];
    if (!std::isfinite(a)) continue;
    std::snprintf(buf, sizeof buf, " %s %.2f", std::string(ModeAbbreviation(ModeAt(i))).c_str(), a);
    out += buf;
  }
  out += "\nframe cues (fired / the mode it supports was true):";
  for (const auto& c : r.cues) {
    std::snprintf(buf, sizeof buf, " %s %d/%d", c.cue.c_str(), c.fired, c.supported_true);
    out += buf;
  }
  out += "\n";
  return out;
}

}  // namespace locomem::agent::local
