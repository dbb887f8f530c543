// LtmStore: decision records through the group commit (ltm_store_write.cc),
// in the same savepoint as their event (docs/DECISIONS.md).
#include "locomem/memory/decision_log.h"
#include "locomem/memory/ltm_store.h"

namespace locomem::memory {

Result<std::string> LtmStore::AddWithDecision(const LtmEvent& event, DecisionRecord& record) {
  if (event.id.empty() || record.event_id != event.id) {
    return FailedPrecondition("a decision record must name its event's id ('" + event.id + "'), not '" +
                              record.event_id + "'");
  }
  const std::vector<LtmEvent> one{event};
  LOCOMEM_ASSIGN_OR_RETURN(auto ids, Enqueue(one, &record));
  return ids.front();
}

Status LtmStore::AddDecision(DecisionRecord& record) {
  if (record.event_id.empty()) return InvalidArgument("a decision record needs an event id");
  if (record.ns.empty()) record.ns = kDefaultNamespace;
  const std::vector<LtmEvent> none;
  return Enqueue(none, &record).status();
}

namespace {

class LtmDecisionRecorder final : public DecisionRecorder {
 public:
  explicit LtmDecisionRecorder(LtmStore& store) : store_(store) {}
  Result<std::string> AddLtmEventWithDecision(const LtmEvent& event, DecisionRecord& record) override {
    return store_.AddWithDecision(event, record);
  }
  Status AddDecision(DecisionRecord& record) override { return store_.AddDecision(record); }

 private:
  LtmStore& store_;
};

}  // namespace

std::shared_ptr<DecisionRecorder> MakeLtmDecisionRecorder(LtmStore& store) {
  return std::make_shared<LtmDecisionRecorder>(store);
}

}  // namespace locomem::memory
