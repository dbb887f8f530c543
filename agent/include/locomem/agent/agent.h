// agent::Agent: the whole agent of docs/METHOD.md built from one AgentConfig
// and a memory backend - the perception backends, embedders, safety guard,
// pipelines, the cascade and the speech recogniser - behind one Predict.
//
// Every caller (the prediction service, `locomem eval` in-process and
// `locomem predict`) uses it, so the choice between a pipeline and the
// cascade, the spoken command and the session and feedback rules live here
// once. Transports keep their own concerns (protocol conversion, deadlines,
// queueing, memory reachability) and pass the result on.
//
// Ownership: owns its parts; shares `memory`; the observers are borrowed and
// must outlive it. Thread safety: all methods may be called concurrently,
// except that the events of one session must be submitted one after another
// (the pipeline's contract).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/agent/agent_config.h"
#include "locomem/agent/backend_kind.h"
#include "locomem/agent/cascade/cascade_coordinator.h"
#include "locomem/agent/embedder.h"
#include "locomem/agent/fallback_backend.h"
#include "locomem/agent/pipeline.h"
#include "locomem/agent/speech/speech_recognizer.h"
#include "locomem/ids.h"
#include "locomem/memory/decision.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"

namespace locomem::agent {

/// What an Agent is built with besides its AgentConfig.
struct AgentOptions {
  /// The memory store (may be null for an agent that runs NoMem only, e.g.
  /// one built to check a config).
  std::shared_ptr<memory::MemoryBackend> memory;
  /// false: only AgentConfig::backend is built (its errors fail Create).
  /// true (a service): kLocal and kOpenAi are built as well, so requests
  /// may name either; one that cannot be built is refused per request, and
  /// kOpenAi without an LLM (no api_key, the public base_url) is
  /// FAILED_PRECONDITION saying what to set.
  bool all_backends = false;
  FallbackObserver* backend_fallbacks = nullptr;  ///< the openai backend's fallbacks and breaker
  /// Called once, only when the agent builds the cascade: the observer of
  /// its answers, skips, tokens and queue (owned by the caller, which
  /// creates it only then). Null: none.
  std::function<cascade::CascadeObserver*()> cascade_observer;
  FallbackObserver* recognizer_fallbacks = nullptr;  ///< the openai recogniser's fallbacks
  /// Called after every utterance is heard: its outcome, what was heard, and
  /// the seconds decoding and recognition took.
  std::function<void(const Status&, const std::optional<HeardCommand>&, double)> on_heard;
};

/// One call of Agent::Predict.
struct PredictOptions {
  RequestOptions request;  ///< condition, guard, namespace, deadline, memory access
  /// The backend the request names, as it was sent (a REST or gRPC field):
  /// resolved through BackendKindFromName by the agent. Empty = AgentConfig::backend.
  std::string backend;
  std::string audio;  ///< the spoken command (WAV or Ogg/Opus); empty = none
  /// Cascade, unary: wait for the LLM's revision until request.deadline
  /// (cascade.llm_deadline when unset).
  bool wait_for_llm = false;
  /// Cascade, unary: answer min(100 ms, a tenth of the time left) before
  /// request.deadline, so that the caller still receives it in time.
  bool reply_margin = false;
};

/// The agent's answer to one event.
struct AgentAnswer {
  PredictionResult result;
  bool from_cascade = false;  ///< the cascade answered (the fields below apply)
  /// 0 = the local answer, 1 = the LLM's revision (unary, waited for).
  std::uint32_t revision = 0;
  /// Streamed (a listener with on_revision): the revision follows through it.
  bool provisional = false;
  std::string revision_note;                   ///< what the revision changed, or why there is none
  Mode provisional_mode = Mode::kLevelGround;  ///< the local answer's final mode
  std::optional<cascade::SkipReason> skip;     ///< why no LLM answer was scheduled or came
  std::optional<cascade::Revision> delivered;  ///< unary: the revision, when it came in time
  double asr_ms = -1.0;                        ///< recognising the audio; < 0 without audio
};

/// Agent::Replay's options.
struct ReplayOptions {
  /// The largest difference of any probability still counted as the same.
  double tolerance = 1e-6;
  /// The site's fusion model the record names (DecisionLog::Model); null:
  /// the configured cold model (a record whose namespace had none stored).
  std::shared_ptr<const local::FusionModel> site_model;
};

/// A stored decision run again (docs/DECISIONS.md, Replay).
struct ReplayOutcome {
  memory::DecisionRecord replayed;          ///< the record the replay would write (no chain fields)
  std::vector<std::string> differences;     ///< what differs from the stored record; empty: the same answer
  double max_probability_difference = 0.0;  ///< over every source's distribution and the final probability
};

class Agent {
 public:
  /// Builds every part. Errors name the failing part (INVALID_ARGUMENT for
  /// a bad config).
  static Result<std::unique_ptr<Agent>> Create(const AgentConfig& cfg, AgentOptions options = {});
  /// Shutdown().
  ~Agent();
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  /// Checks a call before any work is done for it (a service does this
  /// before queueing): the audio's size and that a recogniser exists
  /// (FAILED_PRECONDITION saying why not), then the backend
  /// (FAILED_PRECONDITION when known but not runnable here, INVALID_ARGUMENT
  /// listing the available ones when unknown).
  [[nodiscard]] Status CheckCall(const PredictOptions& options) const;
  /// A fresh event id (for callers that name an event before it runs).
  std::string NewEventId();

  /// One event with decoded frames: recognises its audio (PredictOptions),
  /// then runs it through the pipeline of the backend, or the cascade. With
  /// the cascade, `listener.on_revision` set streams the LLM's revision to it
  /// (docs/CASCADE.md delivery contract); without it the call is unary.
  /// Errors are those of CheckCall, the recogniser and the pipeline (an
  /// invalid event is INVALID_ARGUMENT naming the field).
  Result<AgentAnswer> Predict(Event event, const PredictOptions& options,
                              cascade::CascadeListener listener = {});

  /// Recognises the call's audio into the event (its command and
  /// Event::heard), for a caller that recognises before it queues the
  /// event (a service's speech stage) and then predicts it with
  /// `options.audio` empty. Returns the milliseconds recognition took.
  /// Errors: CheckCall's audio errors, and the recogniser's (bounded by
  /// options.request.deadline).
  Result<double> Recognize(Event& event, const PredictOptions& options);

  /// The session's STM as of its newest entry. NOT_FOUND when it has none;
  /// INVALID_ARGUMENT for an id no event could have.
  Result<StmContext> Session(const std::string& session_id, std::optional<Deadline> deadline = {});
  /// Ends a session: the cascade commits its pending event, the STM is
  /// cleared and every pipeline forgets the session's counters. Returns
  /// whether the session had STM.
  Result<bool> EndSession(const std::string& session_id, std::optional<Deadline> deadline = {});

  /// Feedback on an earlier event: which events the caller may label.
  struct FeedbackScope {
    std::string session_id;                                ///< non-empty: the event must be of this session
    std::function<bool(const LtmEvent&)> may_read_memory;  ///< null: every event
  };
  /// Stores `mode` as the confirmed mode of LTM event `event_id`. An event
  /// outside `scope` answers exactly as one that does not exist (NOT_FOUND),
  /// so a caller learns nothing about other tenants' events.
  Result<LtmEvent> Feedback(const std::string& event_id, Mode mode, const FeedbackScope& scope = {},
                            std::optional<Deadline> deadline = {});

  /// Runs a stored decision again with its kept inputs: the same frames and
  /// words, and what memory answered then (the replay context), through the
  /// pipeline of the record's backend under this agent's config. Reads and
  /// writes no memory. Compares every evidence source, the fused and final
  /// answer, the guard's action and the confirmation flag.
  /// FAILED_PRECONDITION: inputs kept without a replay context, or an LLM's
  /// answer (not reproducible bit for bit); DATA_LOSS: the inputs do not
  /// match the record's hashes; otherwise the pipeline's errors.
  Result<ReplayOutcome> Replay(const memory::DecisionRecord& record, const memory::DecisionInputs& inputs,
                               const ReplayOptions& options = {});

  /// Sessions with per-session state in the pipelines, after forgetting
  /// those idle past PipelineConfig::session_idle_eviction.
  std::size_t SessionStateCount();
  /// Stops the cascade (its queued LLM revisions are resolved). Idempotent.
  void Shutdown();

  [[nodiscard]] const AgentConfig& config() const { return cfg_; }
  /// What answers, for logs and reports: "local", "openai", or
  /// "cascade (local + MODEL)".
  [[nodiscard]] std::string Describe() const;
  /// The perception backend of AgentConfig::backend (for the cascade: its
  /// local fast path), e.g. to import calibration events with.
  [[nodiscard]] std::shared_ptr<PerceptionBackend> backend() const { return default_backend_; }
  [[nodiscard]] std::shared_ptr<TextEmbedder> text_embedder() const { return text_; }
  [[nodiscard]] std::shared_ptr<ImageEmbedder> image_embedder() const { return image_; }
  /// The cascade (AgentConfig::backend kCascade); null otherwise.
  [[nodiscard]] cascade::CascadeCoordinator* cascade() const { return cascade_.get(); }

 private:
  Agent(AgentConfig cfg, AgentOptions options);
  Status Build();
  Status BuildBackends();
  Status BuildRecognizer();
  Status Hear(Event& event, const PredictOptions& options, AgentAnswer& answer);
  /// CheckCall's audio checks.
  Status CheckAudio(const PredictOptions& options) const;
  /// The backend a call runs on: CheckCall's backend errors, or the kind.
  Result<BackendKind> BackendOf(const PredictOptions& options) const;
  Result<AgentAnswer> PredictCascade(Event event, const PredictOptions& options,
                                     cascade::CascadeListener listener);

  const AgentConfig cfg_;
  AgentOptions options_;
  std::shared_ptr<TextEmbedder> text_;
  std::shared_ptr<ImageEmbedder> image_;
  std::map<BackendKind, std::unique_ptr<Pipeline>> pipelines_;  ///< immutable once built
  std::shared_ptr<PerceptionBackend> default_backend_;
  std::unique_ptr<cascade::CascadeCoordinator> cascade_;
  /// Backends known but not runnable here, with what is missing.
  std::map<BackendKind, std::string> unavailable_;
  std::shared_ptr<speech::SpeechRecognizer> recognizer_;
  std::string recognizer_missing_;  ///< why audio is refused when recognizer_ is null
  IdGenerator event_ids_{"evt"};
};

}  // namespace locomem::agent
