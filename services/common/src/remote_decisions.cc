#include "locomem/service/remote_decisions.h"

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/service/convert.h"
#include "locomem/service/convert_decision.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::service {
namespace {

using transport::FromGrpcStatus;

void SetChain(const v1::DecisionChainLink& link, memory::DecisionRecord& record) {
  record.ns = link.namespace_();
  record.seq = link.seq();
  record.prev_sha256 = link.prev_sha256();
  record.record_sha256 = link.record_sha256();
}

class RemoteDecisionRecorder final : public memory::DecisionRecorder {
 public:
  explicit RemoteDecisionRecorder(std::shared_ptr<RemoteMemory> memory) : memory_(std::move(memory)) {}

  Result<std::string> AddLtmEventWithDecision(const LtmEvent& event,
                                              memory::DecisionRecord& record) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::AddLtmEventRequest req;
    ToProto(event, req.mutable_event(), /*with_embeddings=*/true);
    ToProto(record, req.mutable_decision());
    v1::AddLtmEventResponse resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().AddLtmEvent(&ctx, req, &resp)));
    if (!resp.has_decision())
      return FailedPrecondition(
          "the memory service stored the event but not its decision record (a "
          "locomem-memory that keeps no records)");
    SetChain(resp.decision(), record);
    return resp.id();
  }

  Status AddDecision(memory::DecisionRecord& record) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::AddDecisionRequest req;
    ToProto(record, req.mutable_decision());
    v1::AddDecisionResponse resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().AddDecision(&ctx, req, &resp)));
    SetChain(resp.decision(), record);
    return Status::Ok();
  }

 private:
  std::shared_ptr<RemoteMemory> memory_;
};

class RemoteDecisionLog final : public memory::DecisionLog {
 public:
  explicit RemoteDecisionLog(std::shared_ptr<RemoteMemory> memory) : memory_(std::move(memory)) {}

  Result<memory::DecisionRecord> Get(const std::string& ns, const std::string& event_id) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::DecisionRecord resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().GetDecision(&ctx, Key(ns, event_id), &resp)));
    return FromProto(resp);
  }

  Result<memory::DecisionPage> List(const memory::DecisionQuery& q) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::ListStoredDecisionsRequest req;
    req.set_namespace_(q.ns);
    if (q.session_id) req.set_session_id(*q.session_id);
    if (q.from) req.set_from(*q.from);
    if (q.to) req.set_to(*q.to);
    if (q.mode) req.set_mode(ToProto(*q.mode));
    if (q.needs_confirmation) req.set_needs_confirmation(*q.needs_confirmation);
    if (q.principal) req.set_principal(*q.principal);
    req.set_limit(q.limit);
    req.set_after_seq(q.after_seq);
    v1::ListStoredDecisionsResponse resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().ListStoredDecisions(&ctx, req, &resp)));
    memory::DecisionPage page;
    for (const auto& d : resp.decisions()) {
      LOCOMEM_ASSIGN_OR_RETURN(memory::DecisionRecord r, FromProto(d));
      page.records.push_back(std::move(r));
    }
    page.next_seq = resp.next_seq();
    return page;
  }

  Result<std::vector<std::string>> Namespaces() override { return NotOverTheApi("listing namespaces"); }
  Result<memory::ChainReport> Verify(const std::string&) override { return NotOverTheApi("verifying"); }
  Result<StoredModel> Model(const std::string&, const std::string&) override {
    return NotOverTheApi("reading a model by id");
  }

  Result<memory::DecisionInputs> Inputs(const std::string& ns, const std::string& event_id) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::DecisionInputsBytes resp;
    LOCOMEM_RETURN_IF_ERROR(
        FromGrpcStatus(memory_->stub().GetDecisionInputs(&ctx, Key(ns, event_id), &resp)));
    return FromProto(resp);
  }

  Status PutConfig(const std::string& sha256, const std::string& text) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::PutDecisionConfigRequest req;
    req.set_sha256(sha256);
    req.set_body(text);
    v1::PutDecisionConfigResponse resp;
    return FromGrpcStatus(memory_->stub().PutDecisionConfig(&ctx, req, &resp));
  }

  Result<std::string> Config(const std::string& sha256) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::GetDecisionConfigRequest req;
    req.set_sha256(sha256);
    v1::PutDecisionConfigRequest resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().GetDecisionConfig(&ctx, req, &resp)));
    return resp.body();
  }

  Result<memory::InputsPruned> PruneInputs(const memory::InputRetention& retention, double /*now*/) override {
    // The memory service prunes against its own clock.
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::PruneDecisionInputsRequest req;
    req.set_retention_days(retention.retention_days);
    req.set_max_bytes(retention.max_bytes);
    v1::PruneDecisionInputsResponse resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().PruneDecisionInputs(&ctx, req, &resp)));
    return memory::InputsPruned{resp.by_age(), resp.by_size(), resp.bytes(), resp.kept(), resp.kept_bytes()};
  }

  Status AddFeedback(memory::DecisionFeedback& f) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::AddDecisionFeedbackRequest req;
    req.set_namespace_(f.ns);
    req.set_event_id(f.event_id);
    req.set_confirmed_mode(ToProto(f.confirmed_mode));
    req.set_principal(f.principal);
    req.set_at(f.at);
    v1::DecisionFeedback resp;
    LOCOMEM_RETURN_IF_ERROR(FromGrpcStatus(memory_->stub().AddDecisionFeedback(&ctx, req, &resp)));
    f.decision_seq = resp.decision_seq();
    f.decision_sha256 = resp.decision_sha256();
    return Status::Ok();
  }

  Result<std::vector<memory::DecisionFeedback>> FeedbackOf(const std::string& ns,
                                                           const std::string& event_id) override {
    grpc::ClientContext ctx;
    memory_->Prepare(&ctx, {});
    v1::ListDecisionFeedbackResponse resp;
    LOCOMEM_RETURN_IF_ERROR(
        FromGrpcStatus(memory_->stub().ListDecisionFeedback(&ctx, Key(ns, event_id), &resp)));
    std::vector<memory::DecisionFeedback> out;
    for (const auto& f : resp.feedback()) out.push_back(FromProto(f, ns, event_id));
    return out;
  }

 private:
  static v1::GetStoredDecisionRequest Key(const std::string& ns, const std::string& event_id) {
    v1::GetStoredDecisionRequest req;
    req.set_namespace_(ns);
    req.set_event_id(event_id);
    return req;
  }
  static Status NotOverTheApi(const std::string& what) {
    return Status(StatusCode::kUnimplemented,
                  what +
                      " is not offered over the memory service's API: run locomem decisions --db/--postgres "
                      "on its store");
  }

  std::shared_ptr<RemoteMemory> memory_;
};

}  // namespace

std::shared_ptr<memory::DecisionRecorder> MakeRemoteDecisionRecorder(std::shared_ptr<RemoteMemory> memory) {
  return std::make_shared<RemoteDecisionRecorder>(std::move(memory));
}

memory::DecisionLogOpener RemoteDecisionLogOpener(std::shared_ptr<RemoteMemory> memory) {
  return [memory]() -> Result<std::unique_ptr<memory::DecisionLog>> {
    return std::unique_ptr<memory::DecisionLog>(new RemoteDecisionLog(memory));
  };
}

}  // namespace locomem::service
