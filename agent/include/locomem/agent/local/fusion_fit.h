// Fitting the fusion model (fusion_model.h) on a labelled walk.
//
// The procedure (docs/LOCAL_BACKEND.md, "Fitted fusion"):
//   1. The walk is cut into `folds` contiguous blocks of time. For each
//      block, a scratch long-term memory holds the labelled events of the
//      other blocks (as `locomem memory import` stores them), and the frame
//      classifier is fitted on them. Every event of the block is then scored
//      by each source as the pipeline would score it: the command and frame
//      cues (no memory), the transition prior from the labelled modes of the
//      previous 45 s, place recall and the retrieved memories' vote against
//      the scratch memory, the frame classifier. No source scores an event
//      that is in its own memory.
//   2. The weights are the minimum of the multinomial log-loss over these
//      out-of-fold source outputs plus l2/2 * |w - w_prior|^2, with w >= 0
//      (projected Newton; convex, so the answer does not depend on a start).
//   3. Calibration: the weights are fitted again without each block, the
//      block's fused logits are computed, and the temperature and its
//      conflict slope are chosen on these nested out-of-fold logits (grid,
//      least log-loss). The report's figures are of these nested predictions.
//   4. The frame classifier's scale is chosen the same way (out of fold).
// Hyperparameters (folds, l2, the grids) are fixed in FusionFitOptions and
// documented with why; nothing is chosen by looking at evaluation figures.
//
// Namespace: locomem::agent::local. Thread safety: a free function; the
// embedders must be usable from the calling thread.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "locomem/agent/embedder.h"
#include "locomem/agent/local/fusion_model.h"
#include "locomem/agent/local/local_backend_config.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"

namespace locomem::agent::local {

struct FusionFitOptions {
  /// Contiguous blocks of the walk (>= 2; at most half the walk's events).
  /// Five keeps four fifths of the walk in memory for each block, close to a
  /// calibrated site.
  int folds = 5;
  /// Strength of the pull towards `prior`'s weights. 2 is about the
  /// curvature two events add: a short walk stays near the prior, a long one
  /// decides for itself.
  double l2 = 2.0;
  /// Centre of the L2 pull and of the fields that are not fitted
  /// (hazard_cost, source_floor). Null: weights of 1 (every source counts
  /// as given), hazard cost 2, floor 0.02.
  std::shared_ptr<const FusionModel> prior;
  /// False: no frame classifier is fitted (the cold default carries none:
  /// it would be image data of the walk it was fitted on).
  bool fit_frame_classifier = true;
  /// The pipeline's place recall and retrieval sizes and STM window.
  int place_top_k = 8;
  int ltm_top_k = 5;
  double stm_window_seconds = 45.0;
  /// Id and description written into the model.
  std::string id = "fitted";
  std::string description;
};

/// A fresh, empty memory (the fit's scratch memory for one block).
using ScratchMemoryFactory = std::function<Result<std::unique_ptr<memory::MemoryBackend>>()>;

/// Progress of a long fit: (step done, steps in all, what).
using FitProgress = std::function<void(int, int, const std::string&)>;

/// Fewest events a walk needs to be fitted on.
inline constexpr std::size_t kMinFitEvents = 4;

/// Fits the model on the walk in `dir` (the format of calibration.h). A walk
/// of fewer than 2 * folds events is cut into n / 2 blocks. INVALID_ARGUMENT
/// for folds < 2 or l2 < 0; FAILED_PRECONDITION when the walk has fewer than
/// kMinFitEvents events or a single mode (nothing to fit: the cold model
/// stays); the loader's NOT_FOUND / INVALID_ARGUMENT for a missing or bad
/// walk; errors of embedding or memory name the event.
Result<FusionModel> FitFusionModel(const std::string& dir, const ScratchMemoryFactory& scratch,
                                   TextEmbedder& text, ImageEmbedder& image,
                                   const LocalBackendConfig& backend, const FusionFitOptions& options = {},
                                   const FitProgress& progress = {});

/// A fitted model and the record memory stored it under.
struct StoredFusionModel {
  FusionModel model;  ///< its id is the stored one
  StoredModel record;
};

/// Fits the model on the walk in `dir` and stores it as namespace `ns`'s
/// fusion model in `memory` (a new version; replicas pick it up). The prior
/// is `options.prior`, else `backend.fusion_model`, else the cold default.
/// Errors of the fit as FitFusionModel's; of the store as PutModel's.
Result<StoredFusionModel> FitAndStoreFusionModel(const std::string& dir, memory::MemoryBackend& memory,
                                                 const std::string& ns, const ScratchMemoryFactory& scratch,
                                                 TextEmbedder& text, ImageEmbedder& image,
                                                 const LocalBackendConfig& backend,
                                                 FusionFitOptions options = {},
                                                 const FitProgress& progress = {});

/// Human-readable report of a fitted model: the weights, the temperature and
/// the out-of-fold figures, one item per line.
std::string FitReportText(const FusionModel& model);

}  // namespace locomem::agent::local
