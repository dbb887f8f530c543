#include "locomem/eval/inprocess_predictor.h"

#include <system_error>

#include "locomem/agent/embedders.h"
#include "locomem/agent/frames.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/openai_backend.h"
#include "locomem/agent/speech/hearing.h"
#include "locomem/agent/speech/speech_config.h"

namespace locomem::eval {

void FillRecord(const agent::PredictionResult& result, EvalRecord& record) {
  record.predicted_mode = result.final.mode;
  record.initial_mode = result.initial.mode;
  record.confidence = result.final.scores.confidence;
  record.vagueness = result.final.scores.vagueness;
  record.discrepancy = result.final.scores.discrepancy;
  record.importance = result.final.scores.importance;
  record.clarity = result.clarity;
  record.threshold = result.threshold;
  record.refined = result.refined;
  record.guard_override = result.guard.overridden;
  if (result.guard.overridden) record.guard_original_mode = result.guard.original_mode;
  record.backend = result.backend;
  record.fallback_reason = result.fallback_reason;
  record.degraded = result.degraded;
  record.stage_ms.clear();
  for (const auto& t : result.timings) record.stage_ms.emplace_back(t.stage, t.ms);
}

void FillCascadeRecord(const agent::cascade::UnaryAnswer& answer, EvalRecord& record) {
  FillRecord(answer.result, record);
  record.provisional_mode = answer.provisional_mode;
  record.llm_revised = answer.revision > 0;
  if (answer.delivered && answer.delivered->from_llm) {
    record.llm_agreed = answer.delivered->agreed;
    record.revision_changed_mode = answer.delivered->mode_changed;
  }
  if (!record.llm_revised) {
    record.llm_skip = answer.skip ? std::string(agent::cascade::SkipReasonName(*answer.skip)) : "deadline";
  }
}

Result<std::unique_ptr<InProcessPredictor>> InProcessPredictor::Create(InProcessConfig cfg) {
  std::shared_ptr<agent::PerceptionBackend> backend;
  if (cfg.agent.backend == "cascade") {
    // The cascade's fast path is the local backend (also used for calibration);
    // its LLM side is checked here so that a bad config fails before any event.
    LOCOMEM_RETURN_IF_ERROR(agent::cascade::ValidateCascadeConfig(cfg.agent.cascade));
    LOCOMEM_RETURN_IF_ERROR(agent::MakeOpenAiBackend(cfg.agent.llm).status());
    backend = agent::local::MakeLocalBackend(cfg.agent.local);
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(backend, agent::MakePerceptionBackend(cfg.agent.backend, cfg.agent));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto text, agent::MakeTextEmbedder(cfg.agent.embedder));
  LOCOMEM_ASSIGN_OR_RETURN(auto image, agent::MakeImageEmbedder(cfg.agent.embedder));
  LOCOMEM_ASSIGN_OR_RETURN(auto guard, agent::MakeSafetyGuard(cfg.agent));
  if (cfg.work_dir.empty())
    return InvalidArgument("in-process eval needs a work directory for its SQLite files");
  std::error_code ec;
  std::filesystem::create_directories(cfg.work_dir, ec);
  if (ec) return Internal("cannot create " + cfg.work_dir.string() + ": " + ec.message());
  return std::unique_ptr<InProcessPredictor>(new InProcessPredictor(
      std::move(cfg), std::move(backend), std::move(text), std::move(image), std::move(guard)));
}

InProcessPredictor::InProcessPredictor(InProcessConfig cfg, std::shared_ptr<agent::PerceptionBackend> backend,
                                       std::shared_ptr<agent::TextEmbedder> text,
                                       std::shared_ptr<agent::ImageEmbedder> image, agent::SafetyGuard guard)
    : cfg_(std::move(cfg)),
      backend_(std::move(backend)),
      text_(std::move(text)),
      image_(std::move(image)),
      guard_(std::move(guard)) {}

InProcessPredictor::~InProcessPredictor() {
  (void)EndCondition();
}

Status InProcessPredictor::BeginCondition(const std::string& condition) {
  LOCOMEM_RETURN_IF_ERROR(EndCondition());
  const auto cond = agent::ConditionFromName(condition);
  if (!cond) return InvalidArgument("unknown condition '" + condition + "' (nomem, stm, stm+ltm)");
  condition_ = condition;
  std::string slug = condition;
  for (char& c : slug)
    if (c == '+') c = '_';
  db_path_ = cfg_.work_dir / ("eval-" + slug + ".sqlite");
  std::error_code ec;
  std::filesystem::remove(db_path_, ec);
  memory::EmbeddedMemoryConfig mc;
  mc.db_path = db_path_.string();
  LOCOMEM_ASSIGN_OR_RETURN(auto mem, memory::EmbeddedMemory::Open(mc));
  memory_ = std::shared_ptr<memory::EmbeddedMemory>(std::move(mem));
  calibration_events_ = 0;
  agent::PipelineConfig pc = cfg_.agent.pipeline;
  pc.condition = *cond;
  pc.guard_enabled = cfg_.guard_enabled;
  if (*cond == agent::Condition::kStmLtm && !cfg_.calibrate_dir.empty()) {
    agent::local::ImportOptions io;
    io.ns = pc.ns;
    io.session_id = "calibration";
    LOCOMEM_ASSIGN_OR_RETURN(auto report, agent::local::ImportLabelledWalk(cfg_.calibrate_dir, *memory_,
                                                                           *text_, *image_, *backend_, io));
    calibration_events_ = static_cast<int>(report.imported);
  }
  if (cfg_.agent.backend == "cascade") {
    agent::AgentConfig ac = cfg_.agent;
    ac.pipeline = pc;
    LOCOMEM_ASSIGN_OR_RETURN(cascade_,
                             agent::cascade::MakeCascadeCoordinator(ac, memory_, text_, image_, guard_));
  } else {
    pipeline_ = std::make_unique<agent::Pipeline>(pc, backend_, text_, image_, memory_, guard_);
  }
  session_id_ = "eval-" + slug;
  return Status::Ok();
}

Status InProcessPredictor::Predict(const DatasetEvent& event, const std::string& grid_jpeg,
                                   EvalRecord& record) {
  if (!pipeline_ && !cascade_) return FailedPrecondition("Predict called before BeginCondition");
  auto frames = agent::DecodeGrid(grid_jpeg);
  if (!frames.ok()) return frames.status().WithContext(event.image_path.string());
  agent::Event ev;
  ev.session_id = session_id_;
  ev.event_id = event.id;
  ev.timestamp = event.start;
  ev.command = event.command;
  ev.frames = std::move(frames).value();
  if (!event.audio_path.empty()) {
    if (!recognizer_) {
      LOCOMEM_ASSIGN_OR_RETURN(recognizer_, agent::speech::MakeSpeechRecognizer(cfg_.agent.speech));
    }
    if (!recognizer_) return FailedPrecondition("events with audio need a recogniser (speech.recognizer is none)");
    LOCOMEM_ASSIGN_OR_RETURN(const std::string audio, ReadFileBytes(event.audio_path));
    ev.command.clear();  // the utterance gives the command
    LOCOMEM_RETURN_IF_ERROR(agent::speech::Hear(ev, audio, *recognizer_, cfg_.agent.speech.limits, {})
                                .WithContext(event.audio_path.string()));
  }
  if (cascade_) {
    agent::RequestOptions o;
    o.deadline = std::chrono::steady_clock::now() + cfg_.agent.cascade.llm_deadline;
    LOCOMEM_ASSIGN_OR_RETURN(auto answer, cascade_->PredictUnary(std::move(ev), o, /*wait_for_llm=*/true));
    FillCascadeRecord(answer, record);
    return Status::Ok();
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto result, pipeline_->Predict(std::move(ev)));
  FillRecord(result, record);
  return Status::Ok();
}

Status InProcessPredictor::EndCondition() {
  Status st;
  if (pipeline_) pipeline_->EndSession(session_id_);
  if (cascade_) {
    cascade_->EndSession(session_id_);
    cascade_->Shutdown();  // joins its LLM workers before memory closes
    cascade_.reset();
  }
  if (memory_) {
    auto cleared = memory_->ClearSession(session_id_);
    if (!cleared.ok()) st = cleared.status();
    const Status closed = memory_->Close();
    if (st.ok() && !closed.ok()) st = closed;
  }
  pipeline_.reset();
  memory_.reset();
  if (!db_path_.empty()) {
    std::error_code ec;
    // SQLite may leave -wal/-shm companions next to the file.
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::remove(db_path_.string() + suffix, ec);
    }
    db_path_.clear();
  }
  return st;
}

std::string InProcessPredictor::Describe() const {
  if (cfg_.agent.backend == "cascade") return "in-process cascade (local + " + cfg_.agent.llm.model + ")";
  return "in-process " + std::string(backend_->name());
}

}  // namespace locomem::eval
