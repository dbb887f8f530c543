// The per-event pipeline of docs/METHOD.md: perception, STM update, clarity,
// refinement with LTM, LTM store, and the safety guard.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locomem/agent/embedder.h"
#include "locomem/agent/event.h"
#include "locomem/agent/perception_backend.h"
#include "locomem/agent/safety_guard.h"
#include "locomem/condition.h"
#include "locomem/memory/decision.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"

namespace locomem::agent {

/// The memory condition and its one name table (locomem/condition.h, in
/// locomem_common so that clients without the agent parse the same names).
using locomem::Condition;
using locomem::ConditionFromName;
using locomem::ConditionName;

/// Defaults equal docs/METHOD.md's table.
struct PipelineConfig {
  Condition condition = Condition::kStmLtm;
  bool guard_enabled = true;
  /// The guard judges against a previous mode only if it was captured at most
  /// this many seconds before the event (capture times). Equal to the STM
  /// retention window (memory::StmConfig::retention_seconds, 45 s) so that
  /// NoMem and degraded runs judge against the same history as STM does.
  double guard_window_seconds = 45.0;
  std::string ns = "default";
  // clarity = w_v*(1-vagueness) + w_d*(1-discrepancy) + w_c*confidence
  double clarity_w_vagueness = 0.3;
  double clarity_w_discrepancy = 0.5;
  double clarity_w_confidence = 0.2;
  // threshold = min(max, base + step * cycles_so_far)
  double threshold_base = 0.35;
  double threshold_step = 0.01;
  double threshold_max = 0.75;
  int ltm_top_k = 5;
  /// Place recall: on every STM+LTM event, the stored events whose frames
  /// look most like this one's are retrieved (before perception) and given
  /// to the backend (PerceptionContext::place_memories). 0 turns it off.
  int place_top_k = 8;
  /// Memory conflict: an STM+LTM event is refined whatever its clarity when
  /// at least `conflict_min_events` recalled places with a trusted mode
  /// (confirmed or self-labelled) look like this one (set similarity >=
  /// `conflict_similarity`) and most of them name a mode other than the
  /// perception's: the words say one thing, remembered scenes another.
  /// 0 events turns it off.
  int conflict_min_events = 2;
  double conflict_similarity = 0.7;
  /// Self-labelled memory: an event is stored with LabelSource::kSelfLabelled
  /// when it was not refined or overridden by the guard and its perception
  /// scores say the command was clear and consistent with frames and memory:
  /// vagueness <= max, discrepancy <= max, confidence >= min.
  double self_label_max_vagueness = 0.35;
  double self_label_max_discrepancy = 0.25;
  double self_label_min_confidence = 0.8;
  /// A session's cycle count and last mode are forgotten once it was idle
  /// this long (set it to the STM's idle eviction, so both forget together);
  /// zero keeps them until EndSession.
  std::chrono::steady_clock::duration session_idle_eviction = std::chrono::minutes(30);
};

struct DeferredStore;
struct PredictionResult;

/// What a redacted memory shows instead of its command and summary.
inline constexpr const char* kRedactedMemory = "(an event of another session)";

/// Per-request overrides (from the API).
struct RequestOptions {
  std::optional<Condition> condition;
  std::optional<bool> guard_enabled;
  std::optional<std::string> ns;
  std::optional<Deadline> deadline;
  /// Which retrieved LTM events the caller may read. A hit it may not read
  /// (another tenant's session) keeps its mode, scores and similarities, so
  /// it still counts as evidence, but its id, session, command and summary
  /// are replaced by kRedactedMemory before the backend or the result sees
  /// them. Null = every hit is readable.
  std::function<bool(const LtmEvent&)> may_read_memory;
  /// The caller knows the memory store is unreachable (e.g. its health
  /// probe failed): the event runs as NoMem without touching memory, and the
  /// result is degraded. The pipeline decides this downgrade, once.
  bool memory_unreachable = false;

  // --- Deferred storing (the cascade backend; see Pipeline::Commit). ---
  /// When true, step 7 (STM append, LTM store) and the session's cycle count
  /// are NOT done by Predict: the result carries `deferred`, and the caller
  /// must call Commit() with the result it wants remembered before the
  /// session's next event is predicted.
  bool defer_store = false;
  /// Use this backend instead of the pipeline's own for this event (same
  /// memory, embedders, guard and session counters). Null = the pipeline's.
  std::shared_ptr<PerceptionBackend> backend;
  /// false: the LTM query does not count as a retrieval (no access_count or
  /// importance change), e.g. when an event is predicted a second time.
  std::optional<bool> reinforce_ltm;
  /// Re-predicts an event already predicted with defer_store: reuses that
  /// run's embeddings, STM context, previous mode, cycle count and memory
  /// condition instead of reading memory again, so the second answer is
  /// computed from exactly the same inputs (borrowed; must outlive Predict).
  const DeferredStore* replay = nullptr;

  // --- Decision records (docs/DECISIONS.md) ---
  /// Where the event's decision record goes: written at step 7 (or Commit)
  /// in the same transaction as the LTM write, or alone when the event writes
  /// nothing to LTM. Null: no record.
  std::shared_ptr<memory::DecisionRecorder> decisions;
  /// What the caller knows of the request (principal, receive time, input digests, config).
  memory::DecisionContext decision_context;
  /// Commit of a cascade revision: the answer given first (the record's
  /// outcome), whose revision the committed result is (borrowed).
  const PredictionResult* decision_answered = nullptr;
};

struct StageTiming {
  std::string stage;
  double ms = 0.0;
};

/// What a deferred Predict (RequestOptions::defer_store) still has to write,
/// and the inputs it computed from (for RequestOptions::replay).
struct DeferredStore {
  std::string ns;
  std::string command;
  bool store_stm = false;  ///< STMOnly / STM+LTM and memory reachable
  bool store_ltm = false;  ///< STM+LTM, memory and embedders reachable
  std::vector<float> text_embedding;
  std::vector<float> image_embedding;
  std::vector<float> frame_set;        ///< the event's frame set (place memory)
  std::vector<LtmHit> place_memories;  ///< what place recall found
  /// The namespace's fusion model the run used (null: the backend's cold model).
  std::shared_ptr<const local::FusionModel> fusion_model;
  StmContext stm;                             ///< the context the event was predicted with
  std::optional<PreviousMode> previous_mode;  ///< what the guard compared against
  std::int64_t cycles_so_far = 0;             ///< the session's cycles before this event
  bool degraded = false;                      ///< memory was unreachable during the run
  /// A decision replay (Agent::Replay): every memory answer of the run is
  /// here and memory is not read; `retrieved` is the refinement's LTM answer
  /// (unset: the run did not query LTM).
  bool recorded = false;
  std::optional<std::vector<LtmHit>> retrieved;
};

struct PredictionResult {
  std::string event_id;
  std::string session_id;
  double timestamp = 0.0;
  Condition condition = Condition::kStmLtm;
  Perception initial;  ///< perception before refinement
  Perception final;    ///< after refinement and guard
  double clarity = 0.0;
  double threshold = 0.0;
  bool refined = false;
  /// Why refinement ran: "clarity" (at or below the threshold) or
  /// "memory conflict" (remembered scenes disagree); empty when it did not.
  std::string refine_reason;
  std::vector<LtmHit> retrieved;
  /// Place recall (STM+LTM): remembered events whose frames look like this
  /// event's, best first (PerceptionContext::place_memories).
  std::vector<LtmHit> place_memories;
  /// How the final event was stored in LTM (self-labelled, a prediction, or
  /// a guard override); kPrediction when nothing was stored.
  LabelSource label_source = LabelSource::kPrediction;
  GuardVerdict guard;
  /// What the recogniser heard when the event came with audio (the
  /// transcript is reported also when the text command won).
  std::optional<HeardCommand> heard;
  std::string backend;          ///< backend that produced `final`
  std::string fallback_reason;  ///< set when a fallback backend answered
  bool degraded = false;        ///< memory unreachable: answered as NoMem
  std::int64_t llm_tokens = 0;
  std::vector<StageTiming> timings;
  /// The evidence sources' and the fused distributions behind `final`
  /// (PerceptionOutput::evidence); empty when the backend gives none.
  std::vector<memory::SourceDistribution> evidence;
  std::string model_id;              ///< PerceptionOutput::model_id of `final`
  std::string calibration_model_id;  ///< PerceptionOutput::calibration_model_id of `final`
  /// Wall-clock seconds when the answer was decided (after the guard).
  double decided_at = 0.0;
  /// The decision record's SHA-256 once it was written; empty otherwise
  /// (none asked for, deferred, or its write failed: fallback_reason says why).
  std::string decision_sha256;
  /// Set only by a deferred Predict until Commit() wrote it.
  std::optional<DeferredStore> deferred;
};

/// clarity of docs/METHOD.md.
double Clarity(const Scores& s, const PipelineConfig& cfg);
/// Dynamic threshold for a session that has completed `cycles_so_far` events.
double ClarityThreshold(std::int64_t cycles_so_far, const PipelineConfig& cfg);

/// Runs the pipeline. Thread-safe: events of different sessions run
/// concurrently; events of one session must be submitted in order (the
/// prediction service serialises per session).
class Pipeline {
 public:
  /// `memory` may be null only for deployments that run NoMem exclusively
  /// (other conditions then fail with FAILED_PRECONDITION); the embedders may
  /// be null unless STM+LTM is used. Uses the default SafetyGuard.
  Pipeline(PipelineConfig cfg, std::shared_ptr<PerceptionBackend> backend,
           std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
           std::shared_ptr<memory::MemoryBackend> memory);
  /// Same with a configured guard policy.
  Pipeline(PipelineConfig cfg, std::shared_ptr<PerceptionBackend> backend,
           std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
           std::shared_ptr<memory::MemoryBackend> memory, SafetyGuard guard);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// One event (frames already decoded). Steps, exactly docs/METHOD.md:
  ///  1. validate; generate event_id when empty;
  ///  2. STMOnly/STM+LTM: STM context as of event.timestamp ("stm_read");
  ///  3. STM+LTM only: embed command and frames, and describe the frame set
  ///     ("embed"); place recall: the stored events whose frames look most
  ///     like these, without reinforcement ("place_recall");
  ///  4. Perceive with that context and the recalled places (both empty in
  ///     NoMem) ("perceive");
  ///  5. clarity vs the session threshold (cycles completed so far); in
  ///     STM+LTM when clarity <= threshold: LTM query with both embeddings and
  ///     the event's discrepancy ("ltm_query"), then Refine with the same STM
  ///     context, the hits and the initial perception ("refine"). A failed
  ///     refinement keeps the initial perception (fallback_reason says why);
  ///  6. the guard against the previous mode, if one was captured within
  ///     guard_window_seconds: the newest STM entry, or in NoMem/degraded the
  ///     pipeline's own record of the session's last final mode, with its
  ///     final confidence and capture time ("guard"). A replaced mode's
  ///     confidence becomes its probability (when the backend gave them);
  ///     the chain of thought gets a "Safety guard:" paragraph;
  ///  7. store the final event in LTM (STM+LTM) with the initial perception's
  ///     scores, the embeddings, the frame set and its label source
  ///     (self-labelled when clear and consistent, a guard override, or a
  ///     plain prediction; the LTM id is the event id), then append it to STM
  ///     (STMOnly, STM+LTM) ("store").
  /// Memory UNAVAILABLE/DEADLINE_EXCEEDED never fails the call: the rest runs
  /// as NoMem with degraded=true. Other memory errors (e.g. an out-of-order
  /// timestamp, FAILED_PRECONDITION) and backend errors are returned. A
  /// refused event changes nothing: an id the LTM already holds is
  /// ALREADY_EXISTS before the refinement's LTM query (which would reinforce
  /// its hits) and, without refinement, at the LTM store, before STM.
  Result<PredictionResult> Predict(Event event, const RequestOptions& opts = {});
  /// Step 7 for a result of a deferred Predict: appends `result.final` to the
  /// session's STM and stores it in LTM (as Predict would have), counts the
  /// session's cycle and records the final mode, then clears
  /// `result.deferred`. Exactly one result per event may be committed.
  /// Memory UNAVAILABLE/DEADLINE_EXCEEDED marks the result degraded and still
  /// counts the cycle (OK); other memory errors are returned.
  /// FAILED_PRECONDITION when the result has nothing deferred.
  Status Commit(PredictionResult& result, const RequestOptions& opts = {});
  /// Forgets the per-session cycle counter (the STM is cleared via memory).
  void EndSession(const std::string& session_id);
  /// Forgets sessions idle past PipelineConfig::session_idle_eviction; returns how many.
  std::size_t EvictIdleSessions();
  /// Sessions with a cycle count (idle ones may be counted until evicted).
  [[nodiscard]] std::size_t SessionCount() const;

  [[nodiscard]] const PipelineConfig& config() const;
  [[nodiscard]] const SafetyGuard& guard() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace locomem::agent
