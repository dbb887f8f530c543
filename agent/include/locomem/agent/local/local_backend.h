// The local (offline) perception backend: the embedded default.
//
// It implements PerceptionBackend without any model weights or network:
//   - command understanding from a lexicon of how workers talk (verbs,
//     directions, objects, tense, negation, "again"/"back"; content words
//     classified through WordNet, construction idioms through a phrase
//     table a site can extend), giving a distribution over the 12 modes and
//     a vagueness score;
//   - visual evidence from the nine frames with OpenCV (camera motion by
//     optical flow, pitch/brightness of the upper and lower field, repeated
//     horizontal edges such as rungs or steps, clutter in the lower field);
//   - fusion with short-term memory (the recent modes, e.g. after climbing up
//     a ladder the next ladder event is its descent) and, in Refine, with the
//     retrieved long-term memory events (weighted by the composite score,
//     confirmed/labelled events counting more).
// The output is a full, validated Perception: calibrated mode probabilities,
// the four scores, the objects/environment fields, and a chain of thought in
// the sections the LLM prompt uses (frame analysis, command interpretation,
// discrepancy, transition safety) that names the evidence actually used.
//
// Namespace: everything lives in locomem::agent::local.
//
// Determinism: the same event, context and LTM hits give the same output.
// Thread safety: Perceive and Refine may be called concurrently from many
// threads. The only state is a small cache of the last frame analyses (so
// that Refine does not analyse an event's frames again) and a cache of the
// command words looked up in WordNet; neither ever changes an answer.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "locomem/agent/perception_backend.h"

namespace locomem::agent::local {

/// Tuning of the local backend. Every field has a documented default; a
/// default-constructed config is the one the product ships with.
struct LocalBackendConfig {
  // --- Evidence weights (log-linear fusion: each source contributes
  // weight * log(p_source(mode)); the sum is normalised by a softmax). ---
  /// Weight of the command's distribution.
  double command_weight = 1.0;
  /// The command's weight is multiplied by (1 - vagueness_discount *
  /// vagueness): a vague command counts less against frames and memory.
  double vagueness_discount = 0.5;
  /// Weight of the visual (frames) distribution.
  double visual_weight = 1.0;
  /// Weight of the transition prior from the most recent STM modes.
  double stm_weight = 1.0;
  /// Weight of the LTM vote in Refine (retrieved events' modes).
  double ltm_weight = 1.0;
  /// Weight of the place-memory vote (Perceive and Refine): the modes of the
  /// remembered events whose frames look most like these
  /// (PerceptionContext::place_memories), counted as visual evidence whatever
  /// was said. Scaled by how close the best match is and how much trusted
  /// vote there is (place_mass_half).
  double ltm_place_weight = 0.6;
  /// Place vote mass at which the place memory gets half its weight.
  double place_mass_half = 1.0;
  /// Set similarity of the frames that carries no information (scenes of one
  /// site score about 0.25-0.55 against each other), and how far above it a
  /// match counts as the same spot (full strength).
  double place_floor = 0.55;
  double place_span = 0.2;
  /// A place voter's weight falls by a factor e per this much similarity
  /// below the best match.
  double place_kernel = 0.05;
  /// At most this many remembered places vote.
  int place_voters = 5;

  // --- Trust in remembered modes (place memory and LTM vote). ---
  /// Vote multiplier of an event with a confirmed (labelled) mode
  /// (calibration walk, SubmitFeedback): memory trusts these most.
  double ltm_labelled_vote = 1.0;
  /// Vote multiplier of a self-labelled event: the system's own answer to a
  /// clear command that frames and memory agreed with (LabelSource).
  double ltm_self_labelled_vote = 0.6;
  /// Vote multiplier of any other unconfirmed event (the system's own past
  /// answer). Guard overrides never vote.
  double ltm_unlabelled_vote = 0.4;
  /// Hits whose blended similarity is below this do not vote.
  double ltm_min_similarity = 0.0;
  /// Text / image cosine similarity that carries no information (the
  /// default embedders give unrelated events similarities up to about this);
  /// only the part above the floor makes a hit vote.
  double ltm_text_floor = 0.55;
  double ltm_image_floor = 0.45;

  // --- Calibration. ---
  /// Softmax temperature applied to the fused log-scores (>1 flattens).
  double temperature = 0.45;
  /// Floor mixed into every source distribution so no source can veto a
  /// mode completely (epsilon of a uniform mixture).
  double source_floor = 0.02;

  // --- Visual analysis. ---
  /// Frames are analysed at this side length (pixels, square, grayscale);
  /// smaller is faster. Optical flow runs on these downscaled frames.
  int analysis_side = 64;
  /// When false the frames are ignored (command + memory only).
  bool use_visual = true;

  // --- Command language. ---
  /// A site's own command phrases, added to the built-in construction
  /// idioms (docs/LOCAL_BACKEND.md, "Site phrases"): one `words = class[,
  /// class]` per line, '#' comments. The YAML key `command_phrases_file`
  /// names a file whose text is read into this field (and checked) when the
  /// config is loaded. Empty: the built-in table only.
  std::string command_phrases;
};

/// Checks a site phrase text (the format of LocalBackendConfig::
/// command_phrases); InvalidArgument names the first bad line.
Status CheckCommandPhrases(std::string_view text);

/// Creates the local backend. Never fails: an invalid config value is
/// clamped to its nearest valid value (weights >= 0, temperature > 0,
/// vagueness_discount in [0,1], analysis_side in [32, 512]); a NaN or
/// out-of-range LTM floor falls back to its default; command phrases that
/// fail CheckCommandPhrases are ignored with a warning in the log. The returned backend
/// reports name() "local". The caller shares ownership; the backend holds no
/// reference to the config.
std::shared_ptr<PerceptionBackend> MakeLocalBackend(const LocalBackendConfig& cfg = {});

}  // namespace locomem::agent::local
