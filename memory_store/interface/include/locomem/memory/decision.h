// The decision record: one reviewable, tamper-evident record of every answer
// the agent gave (docs/DECISIONS.md).
//
// The pipeline fills a DecisionRecord at its store step and the memory store
// writes it in the same transaction as the event's LTM write (or on its own
// when the event writes nothing to LTM). Each record carries the SHA-256 of
// the previous record of its namespace, so an edited, deleted or reordered
// record breaks the chain (DecisionLog::Verify).
//
// Thread safety: the records are plain values.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/modes.h"
#include "locomem/status.h"
#include "locomem/stored_model.h"
#include "locomem/types.h"

namespace locomem::memory {

// decision_inputs.h: the bytes kept beside a record, and their retention.
struct DecisionInputs;
struct InputRetention;
struct InputsPruned;
struct DecisionFeedback;  // decision_feedback.h

/// Which answers keep their input bytes beside their record (decision_inputs.h).
enum class KeepInputs {
  kNone,            ///< none (the default): the record keeps the hashes only
  kSafetyCritical,  ///< answers whose final or original mode is safety-critical, or that the guard changed
  kAll,             ///< every answer
};

/// How the command reached the agent.
enum class CommandInput { kText = 1, kSpeech = 2, kTextWithSpeech = 3 };

/// One evidence source of the answer (the local backend's fusion terms).
enum class EvidenceSource {
  kCommand = 1,      ///< the words
  kFrameCues = 2,    ///< hand-written cues of the nine frames
  kFrameModel = 3,   ///< the site's fitted frame classifier
  kStmPrior = 4,     ///< the session's short-term history
  kPlaceMemory = 5,  ///< remembered places that look like these frames
  kRetrieved = 6,    ///< the LTM events retrieved for refinement
  kFused = 7,        ///< the answer's distribution
};

/// What the safety guard did with the model's mode.
enum class GuardAction {
  kNotRun = 0,        ///< guard off, or no previous mode within the window
  kAllowed = 1,       ///< the transition is allowed
  kReplaced = 2,      ///< replaced by a safe continuation
  kConservative = 3,  ///< the conservative mode, the worker should confirm
  kKept = 4,          ///< not allowed, but kept (uncertain previous mode, clear command)
};

/// The memory condition the event ran under.
enum class DecisionCondition { kNoMem = 1, kStmOnly = 2, kStmLtm = 3 };

namespace decision_names {
template <typename E>
struct Entry {
  E value;
  std::string_view name;
};
inline constexpr std::array<Entry<CommandInput>, 3> kCommandInput{
    {{CommandInput::kText, "text"},
     {CommandInput::kSpeech, "speech"},
     {CommandInput::kTextWithSpeech, "text+speech"}}};
inline constexpr std::array<Entry<EvidenceSource>, 7> kEvidenceSource{
    {{EvidenceSource::kCommand, "command"},
     {EvidenceSource::kFrameCues, "frame_cues"},
     {EvidenceSource::kFrameModel, "frame_model"},
     {EvidenceSource::kStmPrior, "stm_prior"},
     {EvidenceSource::kPlaceMemory, "place_memory"},
     {EvidenceSource::kRetrieved, "retrieved"},
     {EvidenceSource::kFused, "fused"}}};
inline constexpr std::array<Entry<GuardAction>, 5> kGuardAction{{{GuardAction::kNotRun, "not_run"},
                                                                 {GuardAction::kAllowed, "allowed"},
                                                                 {GuardAction::kReplaced, "replaced"},
                                                                 {GuardAction::kConservative, "conservative"},
                                                                 {GuardAction::kKept, "kept"}}};
inline constexpr std::array<Entry<DecisionCondition>, 3> kDecisionCondition{
    {{DecisionCondition::kNoMem, "nomem"},
     {DecisionCondition::kStmOnly, "stm"},
     {DecisionCondition::kStmLtm, "stm+ltm"}}};
template <typename E, std::size_t N>
constexpr std::string_view NameOf(const std::array<Entry<E>, N>& table, E v) {
  for (const auto& e : table) {
    if (e.value == v) return e.name;
  }
  return "unknown";
}
template <typename E, std::size_t N>
constexpr std::optional<E> ValueOf(const std::array<Entry<E>, N>& table, std::string_view name) {
  for (const auto& e : table) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}
}  // namespace decision_names

/// The one name table of each enum ("text", "speech", ...); nullopt for an unknown name.
inline std::string_view CommandInputName(CommandInput v) {
  return decision_names::NameOf(decision_names::kCommandInput, v);
}
inline std::optional<CommandInput> CommandInputFromName(std::string_view n) {
  return decision_names::ValueOf(decision_names::kCommandInput, n);
}
inline std::string_view EvidenceSourceName(EvidenceSource v) {
  return decision_names::NameOf(decision_names::kEvidenceSource, v);
}
inline std::optional<EvidenceSource> EvidenceSourceFromName(std::string_view n) {
  return decision_names::ValueOf(decision_names::kEvidenceSource, n);
}
inline std::string_view GuardActionName(GuardAction v) {
  return decision_names::NameOf(decision_names::kGuardAction, v);
}
inline std::optional<GuardAction> GuardActionFromName(std::string_view n) {
  return decision_names::ValueOf(decision_names::kGuardAction, n);
}
inline std::string_view DecisionConditionName(DecisionCondition v) {
  return decision_names::NameOf(decision_names::kDecisionCondition, v);
}
inline std::optional<DecisionCondition> DecisionConditionFromName(std::string_view n) {
  return decision_names::ValueOf(decision_names::kDecisionCondition, n);
}

/// One source's distribution over the 12 modes (index ModeIndex(m)).
struct SourceDistribution {
  EvidenceSource source = EvidenceSource::kFused;
  std::array<double, kModeCount> p{};
};

/// A revision of the answer after it was given (the cascade's LLM answer).
struct DecisionRevision {
  Mode mode = Mode::kLevelGround;
  double probability = 0.0;
  double at = 0.0;  ///< wall-clock seconds when the revision was accepted
  std::string backend;
};

/// A stage's duration, in the order the pipeline ran them.
struct DecisionStage {
  std::string stage;
  double ms = 0.0;
};

struct DecisionRecord {
  // --- ids
  std::string event_id;
  std::string session_id;
  std::string ns;
  std::string principal;  ///< the authenticated caller; empty when auth is off
  // --- times (capture: the event's clock; received/answered: the server's wall clock, seconds)
  double capture_time = 0.0;
  double received_at = 0.0;
  double answered_at = 0.0;
  // --- inputs
  CommandInput input = CommandInput::kText;
  std::string command;     ///< the command the agent used (text, or the transcript)
  std::string transcript;  ///< what the recogniser heard (speech only)
  double asr_confidence = 0.0;
  std::string recognizer;
  std::string grid_sha256;   ///< of the encoded grid bytes as received; empty when none
  std::string audio_sha256;  ///< of the audio bytes; empty without audio
  /// Of the replay context kept with the inputs (DecisionInputs::context);
  /// empty when no inputs were kept.
  std::string memory_sha256;
  // --- evidence
  DecisionCondition condition = DecisionCondition::kStmLtm;
  std::vector<SourceDistribution> evidence;  ///< empty when the backend gives no distributions
  // --- outcome
  GuardAction guard = GuardAction::kNotRun;
  Mode original_mode = Mode::kLevelGround;  ///< the model's mode, before the guard
  std::optional<Mode> previous_mode;        ///< what the guard compared against
  bool needs_confirmation = false;
  Mode final_mode = Mode::kLevelGround;
  double final_probability = 0.0;  ///< the final mode's probability (its confidence without a distribution)
  bool refined = false;
  bool degraded = false;
  std::vector<DecisionRevision> revisions;
  std::vector<DecisionStage> timings;
  // --- versions
  std::string config_hash;
  std::string config_version;
  std::string backend;
  std::string model_id;              ///< the backend's model ("local", an LLM model name)
  std::string calibration_model_id;  ///< the fusion model's id (site or cold default)
  // --- chain (set by the store when it writes the record)
  std::int64_t seq = 0;       ///< 1, 2, ... per namespace
  std::string prev_sha256;    ///< of the previous record of the namespace; 64 zeros for the first
  std::string record_sha256;  ///< SHA-256 of prev_sha256 and the canonical body
  /// The body as stored, byte for byte (set by DecisionLog reads; empty
  /// otherwise): what record_sha256 hashes, so a reader can check it.
  std::string stored_body;
  // --- kept beside the record, not in its body (its hashes above bind them)
  std::shared_ptr<const DecisionInputs> inputs;  ///< null: not kept (decisions.keep_inputs)
};

/// What the service knows of a request that the pipeline does not: passed
/// with the request (agent::RequestOptions::decision).
struct DecisionContext {
  std::string principal;
  double received_at = 0.0;
  std::string grid_sha256;
  std::string audio_sha256;
  std::string config_hash;
  std::string config_version;
  /// The bytes as received, when `keep_inputs` may keep them; the record
  /// takes them if its outcome falls under the policy (KeepsInputs).
  std::shared_ptr<const DecisionInputs> inputs;
  KeepInputs keep_inputs = KeepInputs::kNone;
  /// How `inputs` decode, for a replay: each frame's byte length when the
  /// grid is nine frames one after another (empty: one grid image), and the
  /// decoder's working side (agent::FrameLimits::working_side).
  std::vector<std::int64_t> frame_sizes;
  int frame_working_side = 0;
};

/// A filter over one namespace's records, newest capture time last.
struct DecisionQuery {
  std::string ns;
  std::optional<std::string> session_id;
  std::optional<double> from;  ///< capture time, inclusive
  std::optional<double> to;    ///< capture time, exclusive
  std::optional<Mode> mode;    ///< final mode
  std::optional<bool> needs_confirmation;
  /// Only the records answered to this principal (a gateway reading its own).
  std::optional<std::string> principal;
  int limit = 100;
  /// Resume after this sequence number (DecisionPage::next_page_token).
  std::int64_t after_seq = 0;
};

struct DecisionPage {
  std::vector<DecisionRecord> records;
  std::int64_t next_seq = 0;  ///< 0 when there are no more
};

/// Where the chain of one namespace breaks.
struct ChainBreak {
  std::string ns;
  std::int64_t seq = 0;  ///< the stored sequence of the first bad record
  std::string event_id;
  std::string reason;
};

/// The newest record of a namespace's intact chain. A deleted tail leaves an
/// intact shorter chain: only a head kept elsewhere (an earlier verify's
/// output) shows it.
struct ChainHead {
  std::string ns;
  std::int64_t seq = 0;
  std::string record_sha256;
};

struct ChainReport {
  std::int64_t records = 0;
  std::int64_t namespaces = 0;
  std::optional<ChainBreak> first_break;
  std::vector<ChainHead> heads;  ///< of the namespaces verified intact
};

/// Writes the records where the agent's LTM writes go (the pipeline's store
/// step, agent::RequestOptions::decisions). Thread-safe.
class DecisionRecorder {
 public:
  virtual ~DecisionRecorder() = default;
  /// Stores the LTM event and its record in one transaction (both or
  /// neither); sets the record's chain fields. Errors as MemoryBackend::AddLtmEvent.
  virtual Result<std::string> AddLtmEventWithDecision(const LtmEvent& event, DecisionRecord& record) = 0;
  /// Stores a record alone (the event wrote nothing to LTM); sets its chain fields.
  virtual Status AddDecision(DecisionRecord& record) = 0;
};

/// Reads the stored records (decision_log.h has the SQLite and PostgreSQL readers).
class DecisionLog {
 public:
  virtual ~DecisionLog() = default;
  /// The record of an event; NOT_FOUND when none.
  virtual Result<DecisionRecord> Get(const std::string& ns, const std::string& event_id) = 0;
  virtual Result<DecisionPage> List(const DecisionQuery& query) = 0;
  /// Every namespace holding records.
  virtual Result<std::vector<std::string>> Namespaces() = 0;
  /// Walks the chain of `ns` (every namespace when empty) in sequence order.
  virtual Result<ChainReport> Verify(const std::string& ns) = 0;
  /// The inputs kept beside an event's record; NOT_FOUND when it has no
  /// record or none were kept (or they were pruned).
  virtual Result<DecisionInputs> Inputs(const std::string& ns, const std::string& event_id) = 0;
  /// The fitted model a record names (DecisionRecord::calibration_model_id):
  /// every stored version is kept. NOT_FOUND when the namespace has no model
  /// of that id (a cold default model is not stored).
  virtual Result<StoredModel> Model(const std::string& ns, const std::string& model_id) = 0;
  /// Stores the effective configuration records name by `sha256`
  /// (DecisionRecord::config_hash); a second call with the same hash keeps the first.
  virtual Status PutConfig(const std::string& sha256, const std::string& text) = 0;
  /// The configuration of that hash; NOT_FOUND when none is stored.
  virtual Result<std::string> Config(const std::string& sha256) = 0;
  /// Prunes kept inputs past the retention (against `now`, wall-clock
  /// seconds), then the oldest beyond the size cap. The records stay.
  virtual Result<InputsPruned> PruneInputs(const InputRetention& retention, double now) = 0;
  /// Links feedback to the newest record of its event (fills decision_seq
  /// and decision_sha256); NOT_FOUND when the event has no record.
  virtual Status AddFeedback(DecisionFeedback& feedback) = 0;
  /// The feedback linked to the records of an event, oldest first.
  virtual Result<std::vector<DecisionFeedback>> FeedbackOf(const std::string& ns,
                                                           const std::string& event_id) = 0;
};

/// Opens a reader of the stored records, one per concurrent reader (the
/// service pools them): over the LTM file (OpenSqliteDecisionLog), a
/// PostgreSQL database (OpenPostgresDecisionLog) or a remote memory service.
using DecisionLogOpener = std::function<Result<std::unique_ptr<DecisionLog>>()>;

}  // namespace locomem::memory
