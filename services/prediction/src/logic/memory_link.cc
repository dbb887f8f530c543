#include "locomem/prediction/memory_link.h"

#include <spdlog/spdlog.h>

namespace locomem::prediction {

using memory::CallOptions;

// Decorator: bounded deadlines and failure detection around the real store.
class MemoryLink::Monitored final : public memory::MemoryBackend {
 public:
  Monitored(MemoryLink& link, std::shared_ptr<memory::MemoryBackend> inner)
      : link_(link), inner_(std::move(inner)) {}

  Status AppendStm(const std::string& s, const StmEntry& e, const CallOptions& o) override {
    return Watch(inner_->AppendStm(s, e, Bound(o)));
  }
  Result<StmContext> GetStmContext(const std::string& s, std::optional<double> as_of,
                                   const CallOptions& o) override {
    return Watch(inner_->GetStmContext(s, as_of, Bound(o)));
  }
  Result<bool> ClearSession(const std::string& s, const CallOptions& o) override {
    return Watch(inner_->ClearSession(s, Bound(o)));
  }
  Result<std::vector<memory::SessionSummary>> ListSessions(const CallOptions& o) override {
    return Watch(inner_->ListSessions(Bound(o)));
  }
  Result<std::string> AddLtmEvent(const LtmEvent& e, const CallOptions& o) override {
    return Watch(inner_->AddLtmEvent(e, Bound(o)));
  }
  Result<std::vector<std::string>> AddLtmEvents(const std::vector<LtmEvent>& e,
                                                const CallOptions& o) override {
    return Watch(inner_->AddLtmEvents(e, Bound(o)));
  }
  Result<std::vector<LtmHit>> QueryLtm(const LtmQuery& q, const CallOptions& o) override {
    return Watch(inner_->QueryLtm(q, Bound(o)));
  }
  Result<memory::MaintenanceReport> RunMaintenance(std::optional<double> as_of, const std::string& ns,
                                                   const CallOptions& o) override {
    return Watch(inner_->RunMaintenance(as_of, ns, Bound(o)));
  }
  Result<std::vector<memory::NamespaceStats>> GetLtmStats(const std::string& ns,
                                                          const CallOptions& o) override {
    return Watch(inner_->GetLtmStats(ns, Bound(o)));
  }
  Status DeleteLtmEvent(const std::string& id, const CallOptions& o) override {
    return Watch(inner_->DeleteLtmEvent(id, Bound(o)));
  }
  Result<LtmEvent> LabelLtmEvent(const std::string& id, Mode m, const CallOptions& o) override {
    return Watch(inner_->LabelLtmEvent(id, m, Bound(o)));
  }
  Result<LtmEvent> GetLtmEvent(const std::string& id, const CallOptions& o) override {
    return Watch(inner_->GetLtmEvent(id, Bound(o)));
  }
  Result<StoredModel> PutModel(const StoredModel& m, const CallOptions& o) override {
    return Watch(inner_->PutModel(m, Bound(o)));
  }
  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind, const CallOptions& o) override {
    return Watch(inner_->GetModel(ns, kind, Bound(o)));
  }
  bool Reachable() override { return inner_->Reachable(); }

 private:
  // The caller's deadline when it is earlier, else now + the memory timeout:
  // a hung memory service must not hold a prediction for the whole request deadline.
  CallOptions Bound(const CallOptions& o) const {
    CallOptions out = o;
    const auto cap = std::chrono::steady_clock::now() + link_.options_.call_timeout;
    if (!out.deadline || *out.deadline > cap) out.deadline = cap;
    return out;
  }
  Status Watch(Status s) {
    if (s.ok() || !link_.options_.remote) return s;
    if (IsTransportFailure(s)) {
      link_.ReportFailure(s);
      return s;
    }
    if (IsCredentialFailure(s)) {
      // The memory service refused this service's token or certificate: a
      // deployment error, not a bad request. Predictions go on without memory
      // (degraded, the reason names the refusal) instead of failing; the link
      // stays "reachable" (the store answers), so every call shows the reason.
      if (!link_.credential_warned_.exchange(true))
        spdlog::error("memory service refused this service's credentials (check memory.remote): {}",
                      s.ToString());
      return Unavailable("memory service refused the credentials: " + s.ToString());
    }
    return s;
  }
  template <typename T>
  Result<T> Watch(Result<T> r) {
    if (r.ok()) return r;
    return Watch(r.status());  // possibly rewritten (credential refusals)
  }

  MemoryLink& link_;
  std::shared_ptr<memory::MemoryBackend> inner_;
};

MemoryLink::MemoryLink(std::shared_ptr<memory::MemoryBackend> store, Options options)
    : options_(options), store_(std::move(store)), monitored_(std::make_shared<Monitored>(*this, store_)) {}

MemoryLink::~MemoryLink() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (prober_.joinable()) prober_.join();
}

void MemoryLink::Start() {
  SetReachable(store_->Reachable());
  if (options_.remote) prober_ = std::thread([this] { ProbeLoop(); });
}

void MemoryLink::AddListener(std::function<void(bool)> listener) {
  std::lock_guard lock(mu_);
  listeners_.push_back(std::move(listener));
}

bool MemoryLink::IsTransportFailure(const Status& status) {
  return status.code() == StatusCode::kUnavailable || status.code() == StatusCode::kDeadlineExceeded;
}

bool MemoryLink::IsCredentialFailure(const Status& status) {
  return status.code() == StatusCode::kUnauthenticated || status.code() == StatusCode::kPermissionDenied;
}

void MemoryLink::ReportFailure(const Status& status) {
  if (reachable_.load())
    spdlog::warn("memory store call failed, switching to degraded mode: {}", status.ToString());
  SetReachable(false);
  cv_.notify_all();  // probe sooner than the next interval
}

void MemoryLink::SetReachable(bool reachable) {
  if (reachable_.exchange(reachable) == reachable) return;
  if (reachable) spdlog::info("memory store reachable");
  std::vector<std::function<void(bool)>> listeners;
  {
    std::lock_guard lock(mu_);
    listeners = listeners_;
  }
  for (auto& l : listeners) l(reachable);
}

void MemoryLink::ProbeLoop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    cv_.wait_for(lock, options_.probe_interval);
    if (stop_) break;
    lock.unlock();
    const bool ok = store_->Reachable();
    // A call that failed meanwhile wins over a stale "reachable" probe result.
    SetReachable(ok);
    lock.lock();
  }
}

}  // namespace locomem::prediction
