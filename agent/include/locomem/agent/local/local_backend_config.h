// The local backend's configuration (`agent.local`): its tuning, the site's
// command phrases and the off switches of its cues and rules. Beside
// local_backend.h so that the config reader and the backend's parts need
// the settings only, not the backend.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "locomem/agent/local/fusion_model.h"
#include "locomem/status.h"

namespace locomem::agent::local {

/// Off switches of the backend's hand-written cues and rules, one per cue
/// (docs/LOCAL_BACKEND.md, "Ablation"). All are on in the shipped backend.
/// A cue switched off leaves the evidence it would have adjusted as it is
/// (no factor, the flat transition row, the words read without the rule);
/// nothing else changes.
struct LocalRules {
  // --- Frames (visual_model.cc). ---
  bool hazard_overhead = true;  ///< yellow hazard marking above: low space
  bool enclosed_above = true;   ///< dark upper field: low space or seated, not ladders
  bool camera_down = true;      ///< the view moves down: descents
  bool path_obstacle = true;    ///< a box-like object in the path: stepping over a box
  // --- Short-term memory (memory_evidence.cc). ---
  bool after_level_walk = true;  ///< after walking: ladder descents unlikely
  bool after_ladder_up = true;   ///< after a ladder climbed up comes its descent
  // --- Command (command_model.cc). ---
  bool along_surfaces = true;      ///< "down the corridor" is along, not downward
  bool negation = true;            ///< a negator covers the next three words
  bool posture_on_objects = true;  ///< "getting down"/"getting up"/"off" said of a ladder or stairs
  bool up_off_seat = true;         ///< "up off the bench": standing up
  bool walk_over = true;           ///< walking/moving over/across/past: stepping over
  bool climb_over = true;          ///< "climbing over the box" (no ladder): stepping over
  bool seat_alone = true;          ///< a seat named without a posture verb: sitting down
  bool unnamed_obstacles = true;   ///< "these" lean to pipes, "this one" to a box
  bool stairs_first = true;        ///< up/down with no object: stairs before ladders
  bool walking_gait = true;        ///< a walking verb leaves a little mass on stepping over
  bool beneath_low_space = true;   ///< passing beneath something: low space without a bending verb
};

/// One switch of LocalRules by its configuration name.
struct LocalRuleSwitch {
  std::string_view name;    ///< e.g. "path_obstacle": YAML `local.rules.path_obstacle`
  bool LocalRules::*field;  ///< the member it sets
};

/// Every switch of LocalRules, in declaration order (the YAML keys under
/// `local.rules`, the dev tool's `--set rules.NAME=0`).
std::span<const LocalRuleSwitch> LocalRuleSwitches();

/// Tuning of the local backend. Every field has a documented default; a
/// default-constructed config is the one the product ships with.
struct LocalBackendConfig {
  // --- Fusion. ---
  /// The fusion model used where the namespace has no fitted model stored in
  /// LTM (PerceptionContext::fusion_model): null = the built-in cold default
  /// (ColdDefaultFusionModel, locomem/agent/local/fusion_model.h). The YAML
  /// key `fusion_model_file` names a JSON model (`locomem memory fit --out`)
  /// that is read into this field when the config is loaded.
  std::shared_ptr<const FusionModel> fusion_model;

  // --- Place memory (the vote of the remembered events whose frames look
  // most like these, PerceptionContext::place_memories). ---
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

  // --- Ablation. ---
  /// The hand-written cues and rules, each of which can be switched off.
  LocalRules rules;
};

/// Checks a site phrase text (the format of LocalBackendConfig::
/// command_phrases); InvalidArgument names the first bad line.
Status CheckCommandPhrases(std::string_view text);

}  // namespace locomem::agent::local
