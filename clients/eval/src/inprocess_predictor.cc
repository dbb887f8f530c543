#include "locomem/eval/inprocess_predictor.h"

#include <chrono>
#include <system_error>

#include "locomem/agent/agent_factory.h"
#include "locomem/agent/frames.h"
#include "locomem/agent/local/calibration.h"
#include "locomem/agent/local/fusion_fit.h"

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
  record.needs_confirmation = result.final.needs_confirmation || result.guard.needs_confirmation;
  record.backend = result.backend;
  record.fallback_reason = result.fallback_reason;
  record.degraded = result.degraded;
  record.stage_ms.clear();
  for (const auto& t : result.timings) record.stage_ms.emplace_back(t.stage, t.ms);
}

void FillAnswerRecord(const agent::AgentAnswer& answer, EvalRecord& record) {
  FillRecord(answer.result, record);
  if (!answer.from_cascade) return;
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
  // A bad config (backend, LLM, cascade, embedders) fails before any event.
  LOCOMEM_RETURN_IF_ERROR(agent::Agent::Create(cfg.agent).status());
  LOCOMEM_ASSIGN_OR_RETURN(auto guard, agent::MakeSafetyGuard(cfg.agent));
  if (cfg.work_dir.empty())
    return InvalidArgument("in-process eval needs a work directory for its SQLite files");
  std::error_code ec;
  std::filesystem::create_directories(cfg.work_dir, ec);
  if (ec) return Internal("cannot create " + cfg.work_dir.string() + ": " + ec.message());
  return std::unique_ptr<InProcessPredictor>(new InProcessPredictor(std::move(cfg), std::move(guard)));
}

InProcessPredictor::InProcessPredictor(InProcessConfig cfg, agent::SafetyGuard guard)
    : cfg_(std::move(cfg)), guard_(std::move(guard)) {}

InProcessPredictor::~InProcessPredictor() {
  (void)EndCondition();
}

Status InProcessPredictor::BeginCondition(const std::string& condition) {
  LOCOMEM_RETURN_IF_ERROR(EndCondition());
  LOCOMEM_ASSIGN_OR_RETURN(const agent::Condition cond, ParseCondition(condition));
  condition_ = std::string(ConditionName(cond));
  std::string slug = condition_;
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
  agent::AgentConfig ac = cfg_.agent;
  ac.pipeline.condition = cond;
  ac.pipeline.guard_enabled = cfg_.guard_enabled;
  agent::AgentOptions ao;
  ao.memory = memory_;
  LOCOMEM_ASSIGN_OR_RETURN(agent_, agent::Agent::Create(ac, std::move(ao)));
  if (cond == agent::Condition::kStmLtm && !cfg_.calibrate_dir.empty()) {
    agent::local::ImportOptions io;
    io.ns = ac.pipeline.ns;
    io.session_id = "calibration";
    LOCOMEM_ASSIGN_OR_RETURN(
        auto report, agent::local::ImportLabelledWalk(cfg_.calibrate_dir, *memory_, *agent_->text_embedder(),
                                                      *agent_->image_embedder(), *agent_->backend(), io));
    calibration_events_ = static_cast<int>(report.imported);
  }
  if (cond == agent::Condition::kStmLtm && !cfg_.calibrate_dir.empty() && cfg_.fit_site_model) {
    // As `locomem memory import` does: the site's fusion model, fitted on the walk.
    agent::local::FusionFitOptions fo;
    fo.place_top_k = ac.pipeline.place_top_k;
    fo.ltm_top_k = ac.pipeline.ltm_top_k;
    auto fitted = agent::local::FitAndStoreFusionModel(
        cfg_.calibrate_dir, *memory_, ac.pipeline.ns, &memory::EmbeddedMemory::OpenScratch,
        *agent_->text_embedder(), *agent_->image_embedder(), ac.local, fo);
    // A walk too short to fit leaves the cold model in force, as an import would.
    if (!fitted.ok() && fitted.status().code() != StatusCode::kFailedPrecondition) {
      return fitted.status().WithContext("fitting the site's fusion model");
    }
  }
  session_id_ = "eval-" + slug;
  return Status::Ok();
}

Status InProcessPredictor::Predict(const DatasetEvent& event, const std::string& grid_jpeg,
                                   EvalRecord& record) {
  if (!agent_) return FailedPrecondition("Predict called before BeginCondition");
  auto frames = agent::DecodeGrid(grid_jpeg);
  if (!frames.ok()) return frames.status().WithContext(event.image_path.string());
  agent::Event ev;
  ev.session_id = session_id_;
  ev.event_id = event.id;
  ev.timestamp = event.start;
  ev.command = event.command;
  ev.frames = std::move(frames).value();
  agent::PredictOptions call;
  if (!event.audio_path.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(call.audio, ReadFileBytes(event.audio_path));
    ev.command.clear();  // the utterance gives the command
  }
  // The cascade waits for the LLM's revision until cascade.llm_deadline; other backends ignore it.
  call.wait_for_llm = true;
  auto answer = agent_->Predict(std::move(ev), call);
  if (!answer.ok()) {
    return event.audio_path.empty() ? answer.status()
                                    : answer.status().WithContext(event.audio_path.string());
  }
  FillAnswerRecord(*answer, record);
  return Status::Ok();
}

Status InProcessPredictor::EndCondition() {
  Status st;
  if (agent_) {
    auto cleared = agent_->EndSession(session_id_);
    if (!cleared.ok()) st = cleared.status();
    agent_->Shutdown();  // joins the cascade's LLM workers before memory closes
  }
  if (memory_) {
    const Status closed = memory_->Close();
    if (st.ok() && !closed.ok()) st = closed;
  }
  agent_.reset();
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
  return agent_ ? "in-process " + agent_->Describe()
                : "in-process " + std::string(agent::BackendKindName(cfg_.agent.backend));
}

}  // namespace locomem::eval
