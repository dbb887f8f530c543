// The agent facade (see agent.h for the contract).
#include "locomem/agent/agent.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "locomem/agent/agent_factory.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/openai_backend.h"
#include "locomem/agent/speech/hearing.h"
#include "locomem/agent/speech/speech_config.h"

namespace locomem::agent {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The public endpoint without a key is no LLM at all: requests naming the
/// backend must fail at once, not try to connect (and time out) per event.
bool LlmConfigured(const AgentConfig& cfg) {
  return !cfg.llm.api_key.empty() || cfg.llm.base_url != OpenAiConfig{}.base_url;
}

/// Whether AgentConfig::backend names the cascade (docs/CASCADE.md) rather
/// than a single perception backend.
bool UsesCascade(const AgentConfig& cfg) {
  return cfg.backend == BackendKind::kCascade;
}

}  // namespace

std::string Agent::Describe() const {
  if (UsesCascade(cfg_)) return "cascade (local + " + cfg_.llm.model + ")";
  return std::string(BackendKindName(cfg_.backend));
}

Agent::Agent(AgentConfig cfg, AgentOptions options) : cfg_(std::move(cfg)), options_(std::move(options)) {}

Agent::~Agent() {
  Shutdown();
}

Result<std::unique_ptr<Agent>> Agent::Create(const AgentConfig& cfg, AgentOptions options) {
  std::unique_ptr<Agent> agent(new Agent(cfg, std::move(options)));
  LOCOMEM_RETURN_IF_ERROR(agent->Build());
  return agent;
}

Status Agent::Build() {
  LOCOMEM_ASSIGN_OR_RETURN(text_, MakeTextEmbedder(cfg_.embedder));
  LOCOMEM_ASSIGN_OR_RETURN(image_, MakeImageEmbedder(cfg_.embedder));
  LOCOMEM_RETURN_IF_ERROR(BuildBackends());
  return BuildRecognizer();
}

Status Agent::BuildBackends() {
  LOCOMEM_ASSIGN_OR_RETURN(const SafetyGuard guard, MakeSafetyGuard(cfg_));
  const bool cascade = UsesCascade(cfg_);
  std::vector<BackendKind> kinds;
  if (options_.all_backends) {
    kinds = {BackendKind::kLocal, BackendKind::kOpenAi};
  } else if (!cascade) {
    kinds = {cfg_.backend};
  }
  for (const BackendKind kind : kinds) {
    const std::string name(BackendKindName(kind));
    if (options_.all_backends && kind == BackendKind::kOpenAi && !LlmConfigured(cfg_) &&
        cfg_.backend != kind) {
      unavailable_[kind] =
          "backend 'openai' needs an LLM: set agent.llm.api_key (env LOCOMEM_LLM_API_KEY) for the "
          "public endpoint, or agent.llm.base_url (env LOCOMEM_LLM_BASE_URL) of a local server";
      spdlog::info("backend openai not available: no LLM configured");
      continue;
    }
    auto backend = MakePerceptionBackend(kind, cfg_, options_.backend_fallbacks);
    if (!backend.ok()) {
      if (cfg_.backend == kind) return backend.status().WithContext("backend " + name);
      // Only the default backend must be usable; requests naming this one get INVALID_ARGUMENT.
      spdlog::info("backend {} not available: {}", name, backend.status().ToString());
      continue;
    }
    if (cfg_.backend == kind) default_backend_ = *backend;
    pipelines_.emplace(kind, std::make_unique<Pipeline>(cfg_.pipeline, std::move(backend).value(), text_,
                                                        image_, options_.memory, guard));
  }
  if (!cascade) return Status::Ok();
  cascade::CascadeObserver* observer = options_.cascade_observer ? options_.cascade_observer() : nullptr;
  auto made = cascade::MakeCascadeCoordinator(cfg_, options_.memory, text_, image_, guard, observer);
  if (!made.ok()) return made.status().WithContext("backend cascade");
  cascade_ = std::move(made).value();
  // The cascade's fast path (its own pipeline has another instance of it).
  default_backend_ = local::MakeLocalBackend(cfg_.local);
  spdlog::info("cascade: policy {}, local deadline {} ms, LLM {} at {}",
               cascade::LlmPolicyName(cfg_.cascade.policy), cfg_.cascade.local_deadline.count(),
               cfg_.llm.model, cfg_.llm.base_url);
  return Status::Ok();
}

Status Agent::BuildRecognizer() {
  // A recogniser that cannot be made (models missing) only disables audio,
  // which is then refused saying why.
  auto recognizer = speech::MakeSpeechRecognizer(cfg_.speech, options_.recognizer_fallbacks);
  if (!recognizer.ok()) {
    recognizer_missing_ = "audio: no speech recogniser: " + recognizer.status().message();
    spdlog::warn("speech recognition not available: {}", recognizer.status().ToString());
    return Status::Ok();
  }
  recognizer_ = std::move(recognizer).value();
  if (!recognizer_) recognizer_missing_ = "audio: no speech recogniser (speech.recognizer: none)";
  return Status::Ok();
}

Status Agent::CheckAudio(const PredictOptions& options) const {
  if (options.audio.empty()) return Status::Ok();
  LOCOMEM_RETURN_IF_ERROR(speech::CheckAudioSize(options.audio, cfg_.speech.limits));
  if (!recognizer_) return FailedPrecondition(recognizer_missing_);
  return Status::Ok();
}

Status Agent::CheckCall(const PredictOptions& options) const {
  LOCOMEM_RETURN_IF_ERROR(CheckAudio(options));
  return BackendOf(options).status();
}

Result<BackendKind> Agent::BackendOf(const PredictOptions& options) const {
  const std::optional<BackendKind> kind = options.backend.empty() ? std::optional<BackendKind>(cfg_.backend)
                                                                  : BackendKindFromName(options.backend);
  if (kind) {
    if (const auto missing = unavailable_.find(*kind); missing != unavailable_.end())
      return FailedPrecondition(missing->second);
    if (pipelines_.contains(*kind) || (*kind == BackendKind::kCascade && cascade_)) return *kind;
  }
  std::string known;
  for (const auto& [k, p] : pipelines_)
    known += (known.empty() ? "" : ", ") + std::string(BackendKindName(k));
  if (cascade_) known += (known.empty() ? "" : ", ") + std::string(BackendKindName(BackendKind::kCascade));
  return InvalidArgument("backend: '" + options.backend +
                         "' is not configured on this server (available: " + known + ")");
}

std::string Agent::NewEventId() {
  return event_ids_.Next();
}

Result<double> Agent::Recognize(Event& event, const PredictOptions& options) {
  if (options.audio.empty()) return InvalidArgument("audio: the call has no audio to recognise");
  LOCOMEM_RETURN_IF_ERROR(speech::CheckAudioSize(options.audio, cfg_.speech.limits));
  AgentAnswer answer;
  LOCOMEM_RETURN_IF_ERROR(Hear(event, options, answer));
  return answer.asr_ms;
}

Status Agent::Hear(Event& event, const PredictOptions& options, AgentAnswer& answer) {
  if (options.audio.empty()) return Status::Ok();
  if (!recognizer_) return FailedPrecondition(recognizer_missing_);
  const auto start = Clock::now();
  speech::RecognizeOptions ro;
  ro.deadline = options.request.deadline;
  const Status heard = speech::Hear(event, options.audio, *recognizer_, cfg_.speech.limits, ro);
  if (options_.on_heard) options_.on_heard(heard, event.heard, MsSince(start) / 1000.0);
  LOCOMEM_RETURN_IF_ERROR(heard);
  answer.asr_ms = MsSince(start);
  return Status::Ok();
}

Result<AgentAnswer> Agent::Predict(Event event, const PredictOptions& options,
                                   cascade::CascadeListener listener) {
  LOCOMEM_RETURN_IF_ERROR(CheckAudio(options));
  LOCOMEM_ASSIGN_OR_RETURN(const BackendKind backend, BackendOf(options));
  if (event.event_id.empty()) event.event_id = NewEventId();
  AgentAnswer answer;
  LOCOMEM_RETURN_IF_ERROR(Hear(event, options, answer));
  if (backend == BackendKind::kCascade) {
    LOCOMEM_ASSIGN_OR_RETURN(AgentAnswer a, PredictCascade(std::move(event), options, std::move(listener)));
    a.asr_ms = answer.asr_ms;
    return a;
  }
  LOCOMEM_ASSIGN_OR_RETURN(answer.result, pipelines_.at(backend)->Predict(std::move(event), options.request));
  return answer;
}

/// The cascade: the local answer first, the LLM's revision behind it
/// (streamed through the listener, or waited for by a unary call).
Result<AgentAnswer> Agent::PredictCascade(Event event, const PredictOptions& options,
                                          cascade::CascadeListener listener) {
  AgentAnswer answer;
  answer.from_cascade = true;
  if (listener.on_revision) {
    LOCOMEM_ASSIGN_OR_RETURN(cascade::ProvisionalAnswer a,
                             cascade_->Predict(std::move(event), options.request, std::move(listener)));
    answer.provisional = a.revision_pending;
    answer.skip = a.skip;
    if (a.skip)
      answer.revision_note = "no LLM revision (" + std::string(cascade::SkipReasonName(*a.skip)) + ")";
    answer.result = std::move(a.result);
    answer.provisional_mode = answer.result.final.mode;
    return answer;
  }
  RequestOptions ro = options.request;
  if (options.reply_margin && ro.deadline) {
    const auto remaining = *ro.deadline - Clock::now();
    if (remaining > Clock::duration::zero())
      ro.deadline = *ro.deadline - std::min<Clock::duration>(std::chrono::milliseconds(100), remaining / 10);
  }
  LOCOMEM_ASSIGN_OR_RETURN(cascade::UnaryAnswer u,
                           cascade_->PredictUnary(std::move(event), ro, options.wait_for_llm));
  answer.result = std::move(u.result);
  answer.revision = u.revision;
  answer.revision_note = std::move(u.revision_note);
  answer.provisional_mode = u.provisional_mode;
  answer.skip = u.skip;
  answer.delivered = std::move(u.delivered);
  return answer;
}

Result<StmContext> Agent::Session(const std::string& session_id, std::optional<Deadline> deadline) {
  // The same rules as an event's session id: an id no event could have is a
  // bad request (INVALID_ARGUMENT), not an unknown session (NOT_FOUND).
  LOCOMEM_RETURN_IF_ERROR(ValidateSessionId(session_id));
  if (!options_.memory) return FailedPrecondition("the agent has no memory backend");
  LOCOMEM_ASSIGN_OR_RETURN(StmContext stm, options_.memory->GetStmContext(session_id, std::nullopt,
                                                                          memory::CallOptions{deadline}));
  // As of its newest entry a live session always has one entry in its window,
  // so an empty context means the session does not exist (or was ended).
  if (stm.entries.empty()) return NotFound("session '" + session_id + "' has no short-term memory");
  return stm;
}

Result<bool> Agent::EndSession(const std::string& session_id, std::optional<Deadline> deadline) {
  LOCOMEM_RETURN_IF_ERROR(ValidateSessionId(session_id));
  if (!options_.memory) return FailedPrecondition("the agent has no memory backend");
  // The cascade writes its pending record first, so the clear removes it too.
  if (cascade_) cascade_->EndSession(session_id);
  LOCOMEM_ASSIGN_OR_RETURN(const bool existed,
                           options_.memory->ClearSession(session_id, memory::CallOptions{deadline}));
  for (auto& [kind, p] : pipelines_) p->EndSession(session_id);
  return existed;
}

Result<LtmEvent> Agent::Feedback(const std::string& event_id, Mode mode, const FeedbackScope& scope,
                                 std::optional<Deadline> deadline) {
  if (event_id.empty()) return InvalidArgument("event_id is empty");
  if (!options_.memory) return FailedPrecondition("the agent has no memory backend");
  const memory::CallOptions mopts{deadline};
  const std::string not_found = "no LTM event with id '" + event_id + "'";
  auto stored = options_.memory->GetLtmEvent(event_id, mopts);
  if (!stored.ok()) {
    if (stored.status().code() == StatusCode::kNotFound) return NotFound(not_found);
    return stored.status();
  }
  if ((!scope.session_id.empty() && stored->session_id != scope.session_id) ||
      (scope.may_read_memory && !scope.may_read_memory(*stored)))
    return NotFound(not_found);
  return options_.memory->LabelLtmEvent(event_id, mode, mopts);
}

std::size_t Agent::SessionStateCount() {
  std::size_t n = 0;
  for (auto& [kind, p] : pipelines_) {
    p->EvictIdleSessions();
    n += p->SessionCount();
  }
  return n;
}

void Agent::Shutdown() {
  // Queued LLM revisions are resolved (streams get their final revision).
  if (cascade_) cascade_->Shutdown();
}

}  // namespace locomem::agent
