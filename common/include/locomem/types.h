// Domain records shared by memory_store/, agent/ and the services.
//
// Times are capture times in seconds (double). For a live session this is
// Unix time; for a replayed recording it is the offset into the recording.
// Memory never reads the server's clock, so a replay behaves like the live
// session (docs/METHOD.md, STM).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/modes.h"

namespace locomem {

/// The four perception scores, each in [0, 1].
struct Scores {
  double confidence = 0.0;
  double vagueness = 0.0;
  double discrepancy = 0.0;
  double importance = 0.7;
};

/// The full perception record of docs/METHOD.md, as produced by any backend.
/// The words and the scene disagree (a clear command against strong scene
/// evidence): both candidates, so that a gateway can ask the worker.
struct ModeConflict {
  Mode command_mode = Mode::kLevelGround;  ///< what the words say
  double command_probability = 0.0;        ///< its probability in the answer's distribution
  Mode scene_mode = Mode::kLevelGround;    ///< what the frames, history and place memory say
  double scene_probability = 0.0;
};

struct Perception {
  Mode mode = Mode::kLevelGround;
  std::string chain_of_thought;
  Scores scores;
  std::string environment;
  std::string primary_object;
  std::vector<std::string> secondary_objects;
  std::string spatial_relationship;
  std::string short_summary;
  /// Optional full distribution over the 12 modes (index ModeIndex(m)).
  /// Backends that only name one mode leave it empty.
  std::vector<double> mode_probabilities;
  /// The backend is unsure enough that the worker should confirm (a conflict,
  /// a hazardous mode preferred over a more probable routine one, or an
  /// answer more likely wrong than right); `confirmation_reason` says why.
  bool needs_confirmation = false;
  std::string confirmation_reason;
  std::optional<ModeConflict> conflict;
};

/// One event as remembered in a worker session's short-term memory.
struct StmEntry {
  std::string event_id;
  double timestamp = 0.0;
  Mode mode = Mode::kLevelGround;
  std::string command;
  std::string environment;
  std::string primary_object;
  std::string short_summary;
  Scores scores;
};

/// A session's STM as of a time: entries inside the retention window, newest
/// first, and one rendered context line per entry (same order):
/// "At {timestamp}: {mode} in a {environment} environment, interacting with a {primary_object}".
struct StmContext {
  std::vector<StmEntry> entries;
  std::vector<std::string> lines;
  /// Capture time of the session's newest entry, also when it is later than
  /// the time the context was read as of (so a caller can refuse an event
  /// that would go backwards before doing any work). Empty for a session
  /// with no entries, or from a memory service too old to report it.
  std::optional<double> newest_timestamp;
  /// Entries ever appended to the session since it began (or was cleared or
  /// evicted), including those that left the window: the session's cycle
  /// count as the STM knows it, so that any replica serving the session's
  /// next event can derive the clarity threshold. 0 from a memory service too
  /// old to report it.
  std::int64_t session_events = 0;
};

enum class LtmCategory : int { kRoutine = 1, kSafetyCritical = 2 };

/// Where a stored event's mode came from, which decides how much memory
/// trusts it when it votes (a confirmed mode, `LtmEvent::confirmed_mode`,
/// outranks all of these).
enum class LabelSource : int {
  /// The system's answer, not known to be right (vague, contradicted by the
  /// frames or memory, refined, or unconfident).
  kPrediction = 0,
  /// The system's answer to a clear command that the frames and memory
  /// agreed with, given with high confidence: self-labelled memory.
  kSelfLabelled = 1,
  /// The safety guard replaced the model's answer: the stored mode is what
  /// the exoskeleton was told to assist, not what the worker did.
  kGuardOverride = 2,
};

/// One event in long-term memory.
struct LtmEvent {
  std::string id;  ///< Assigned by the store when empty on add.
  std::string ns;  ///< Namespace (a site or one worker); queries never cross it.
  std::vector<float> text_embedding;
  std::vector<float> image_embedding;
  Mode mode = Mode::kLevelGround;
  Scores scores;
  std::string command;
  std::string summary;
  double timestamp = 0.0;        ///< Capture time of the event.
  double importance = 0.7;       ///< Current importance (decayed lazily, see docs/METHOD.md).
  double last_reinforced = 0.0;  ///< Time the importance was last set; decay runs from here.
  std::int64_t access_count = 0;
  LtmCategory category = LtmCategory::kRoutine;
  std::optional<Mode> confirmed_mode;  ///< Label from a supervisor or a calibration walk.
  std::string session_id;              ///< Session the event came from (informational).
  /// Per-frame visual descriptors of the nine frames (locomem/frame_set.h);
  /// empty when the event was stored without them. Compared by set
  /// similarity at retrieval.
  std::vector<float> frame_set;
  LabelSource label_source = LabelSource::kPrediction;

  /// The mode that memory should trust: the confirmed one when labelled.
  [[nodiscard]] Mode effective_mode() const { return confirmed_mode.value_or(mode); }
};

/// A retrieval request (docs/METHOD.md, LTM retrieval).
struct LtmQuery {
  std::string ns;
  std::vector<float> text_embedding;
  std::vector<float> image_embedding;
  double discrepancy = 0.0;  ///< Current event's discrepancy d.
  int top_k = 5;
  bool reinforce = true;  ///< Count this retrieval (access_count, importance boost).
  /// Capture time the query happens at (decay of importance, reinforcement time).
  /// 0 = the newest event time in the namespace.
  double as_of = 0.0;
  /// The current event's frame set (locomem/frame_set.h). When set, the image
  /// similarity of every candidate stored with a frame set of the same length
  /// is their set similarity (the image index only proposes candidates).
  std::vector<float> frame_set;
};

/// One retrieved event with the parts of its score.
struct LtmHit {
  LtmEvent event;
  double text_similarity = 0.0;
  double image_similarity = 0.0;
  double similarity = 0.0;  ///< (1-d)*text + d*image
  double penalty = 0.0;
  double composite = 0.0;  ///< 0.65*sim + 0.2*importance + 0.15*confidence - penalty
};

}  // namespace locomem
