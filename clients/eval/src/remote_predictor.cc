#include "locomem/eval/remote_predictor.h"

#include <grpcpp/grpcpp.h>

#include "locomem/condition.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::eval {
namespace {

Status FromGrpc(const grpc::Status& s, const std::string& what) {
  return transport::FromGrpcStatus(s).WithContext(what);
}

v1::Condition ConditionToProto(Condition c) {
  switch (c) {
    case Condition::kNoMem:
      return v1::NO_MEM;
    case Condition::kStmOnly:
      return v1::STM_ONLY;
    case Condition::kStmLtm:
      return v1::STM_LTM;
  }
  return v1::CONDITION_UNSPECIFIED;
}

std::optional<Mode> ModeFromProto(int v) {
  if (v < 1 || v > kModeCount) return std::nullopt;
  return static_cast<Mode>(v);
}

}  // namespace

Status FillRecordFromProto(const v1::PredictResult& r, EvalRecord& record) {
  const auto mode = ModeFromProto(r.perception().mode());
  if (!mode) return Internal("service returned no locomotion mode for event " + r.event_id());
  record.predicted_mode = mode;
  record.initial_mode = ModeFromProto(r.initial().mode());
  if (!record.initial_mode) record.initial_mode = mode;
  record.confidence = r.perception().scores().confidence();
  record.vagueness = r.perception().scores().vagueness();
  record.discrepancy = r.perception().scores().discrepancy();
  record.importance = r.perception().scores().importance();
  record.clarity = r.clarity();
  record.threshold = r.threshold();
  record.refined = r.refined();
  record.guard_override = r.guard().overridden();
  if (r.guard().overridden()) record.guard_original_mode = ModeFromProto(r.guard().original_mode());
  record.needs_confirmation = r.perception().needs_confirmation() || r.guard().needs_confirmation();
  record.backend = r.backend();
  record.fallback_reason = r.fallback_reason();
  record.degraded = r.degraded();
  record.stage_ms.clear();
  for (const auto& t : r.timings()) record.stage_ms.emplace_back(t.stage(), t.ms());
  return Status::Ok();
}

Result<std::unique_ptr<RemotePredictor>> RemotePredictor::Create(RemoteConfig cfg) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(16 << 20);
  args.SetMaxSendMessageSize(16 << 20);
  auto channel = grpc::CreateCustomChannel(cfg.target, grpc::InsecureChannelCredentials(), args);
  if (!channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10))) {
    return Unavailable("cannot connect to the prediction service at " + cfg.target + " within 10 s");
  }
  auto stub = v1::PredictionService::NewStub(channel);
  return std::unique_ptr<RemotePredictor>(new RemotePredictor(std::move(cfg), std::move(stub)));
}

RemotePredictor::RemotePredictor(RemoteConfig cfg, std::unique_ptr<v1::PredictionService::Stub> stub)
    : cfg_(std::move(cfg)), stub_(std::move(stub)) {}

void RemotePredictor::Prepare(grpc::ClientContext& ctx) const {
  ctx.set_deadline(std::chrono::system_clock::now() + cfg_.deadline);
  if (!cfg_.bearer_token.empty()) ctx.AddMetadata("authorization", "Bearer " + cfg_.bearer_token);
}

Result<v1::PredictResult> RemotePredictor::Call(const v1::PredictRequest& req) {
  grpc::ClientContext ctx;
  Prepare(ctx);
  v1::PredictResult res;
  const grpc::Status s = stub_->Predict(&ctx, req, &res);
  if (!s.ok()) return FromGrpc(s, "Predict " + req.event_id());
  return res;
}

Status RemotePredictor::BeginCondition(const std::string& condition) {
  LOCOMEM_ASSIGN_OR_RETURN(const Condition parsed, ParseCondition(condition));
  condition_ = ConditionToProto(parsed);
  condition_name_ = std::string(ConditionName(parsed));
  std::string slug = condition_name_;
  for (char& c : slug)
    if (c == '+') c = '-';
  session_id_ = "eval-" + cfg_.run_id + "-" + slug;
  ns_ = session_id_;
  calibration_events_ = 0;
  if (condition_ == v1::STM_LTM && !cfg_.calibrate_dir.empty()) return Calibrate();
  return Status::Ok();
}

Status RemotePredictor::Calibrate() {
  LOCOMEM_ASSIGN_OR_RETURN(Dataset walk, LoadDataset(cfg_.calibrate_dir));
  const std::string session = session_id_ + "-calibration";
  for (const DatasetEvent& e : walk.events) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string grid, ReadFileBytes(e.image_path));
    v1::PredictRequest req;
    req.set_session_id(session);
    req.set_event_id("cal-" + cfg_.run_id + "-" + e.id);
    req.set_timestamp(e.start);
    req.set_replay(true);  // the recording's own clock (needs role admin)
    req.set_command(e.command);
    req.set_grid(grid);
    req.set_condition(v1::STM_LTM);
    req.set_backend(cfg_.backend);
    req.set_namespace_(ns_);
    req.set_true_mode(std::string(ModeName(e.true_mode)));
    LOCOMEM_ASSIGN_OR_RETURN(v1::PredictResult res, Call(req));
    grpc::ClientContext ctx;
    Prepare(ctx);
    v1::FeedbackRequest fb;
    fb.set_event_id(res.event_id());
    fb.set_session_id(session);
    fb.set_confirmed_mode(static_cast<v1::LocomotionMode>(static_cast<int>(e.true_mode)));
    v1::FeedbackResponse fr;
    const grpc::Status s = stub_->SubmitFeedback(&ctx, fb, &fr);
    if (!s.ok()) return FromGrpc(s, "SubmitFeedback for calibration event " + e.id);
    ++calibration_events_;
  }
  grpc::ClientContext ctx;
  Prepare(ctx);
  v1::EndSessionRequest end;
  end.set_session_id(session);
  v1::EndSessionResponse er;
  const grpc::Status s = stub_->EndSession(&ctx, end, &er);
  if (!s.ok()) return FromGrpc(s, "EndSession " + session);
  return Status::Ok();
}

Status RemotePredictor::Predict(const DatasetEvent& event, const std::string& grid_jpeg, EvalRecord& record) {
  if (session_id_.empty()) return FailedPrecondition("Predict called before BeginCondition");
  v1::PredictRequest req;
  req.set_session_id(session_id_);
  // Event ids are unique per run and condition (LTM ids derive from them).
  req.set_event_id(session_id_ + "-" + event.id);
  req.set_timestamp(event.start);
  req.set_replay(true);  // the recording's own clock (needs role admin)
  if (event.audio_path.empty()) {
    req.set_command(event.command);
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(*req.mutable_audio(), ReadFileBytes(event.audio_path));
  }
  req.set_grid(grid_jpeg);
  req.set_condition(condition_);
  req.set_backend(cfg_.backend);
  req.set_disable_guard(!cfg_.guard_enabled);
  req.set_namespace_(ns_);
  req.set_wait_for_llm(true);
  req.set_true_mode(std::string(ModeName(event.true_mode)));
  LOCOMEM_ASSIGN_OR_RETURN(v1::PredictResult res, Call(req));
  return FillRecordFromProto(res, record);
}

Status RemotePredictor::EndCondition() {
  if (session_id_.empty()) return Status::Ok();
  grpc::ClientContext ctx;
  Prepare(ctx);
  v1::EndSessionRequest req;
  req.set_session_id(session_id_);
  v1::EndSessionResponse res;
  const grpc::Status s = stub_->EndSession(&ctx, req, &res);
  const std::string session = session_id_;
  session_id_.clear();
  if (!s.ok()) return FromGrpc(s, "EndSession " + session);
  return Status::Ok();
}

std::string RemotePredictor::Describe() const {
  return "service " + cfg_.target;
}

}  // namespace locomem::eval
