// Test doubles of our own interfaces for pipeline tests: a scripted
// PerceptionBackend and a MemoryBackend decorator that can simulate an
// unreachable memory service. Memory itself is the real EmbeddedMemory.
#pragma once

#include <unistd.h>

#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "locomem/agent/perception_backend.h"
#include "locomem/memory/embedded_memory.h"

namespace locomem::agent::testing {

struct BackendCall {
  std::string kind;  ///< "perceive" | "refine"
  std::string command;
  StmContext stm;
  std::vector<LtmHit> ltm;
  Perception initial;
};

/// Answers from FIFO scripts; records every call.
class ScriptedBackend final : public PerceptionBackend {
 public:
  [[nodiscard]] std::string_view name() const override { return "scripted"; }
  void Perceives(Perception p) {
    std::lock_guard l(mu_);
    perceive_.push_back(std::move(p));
  }
  void Refines(Result<Perception> p) {
    std::lock_guard l(mu_);
    refine_.push_back(std::move(p));
  }
  Result<PerceptionOutput> Perceive(const Event& event, const PerceptionContext& ctx) override {
    std::lock_guard l(mu_);
    calls_.push_back({"perceive", event.command, ctx.stm, {}, {}});
    if (perceive_.empty()) return Internal("scripted backend: no perception scripted");
    PerceptionOutput out;
    out.perception = perceive_.front();
    out.usage = Usage{10, 5};
    perceive_.pop_front();
    return out;
  }
  Result<PerceptionOutput> Refine(const Event& event, const PerceptionContext& ctx,
                                  const std::vector<LtmHit>& ltm, const Perception& initial) override {
    std::lock_guard l(mu_);
    calls_.push_back({"refine", event.command, ctx.stm, ltm, initial});
    if (refine_.empty()) return Internal("scripted backend: no refinement scripted");
    Result<Perception> r = refine_.front();
    refine_.pop_front();
    if (!r.ok()) return r.status();
    PerceptionOutput out;
    out.perception = *r;
    out.usage = Usage{20, 7};
    return out;
  }
  std::vector<BackendCall> calls() {
    std::lock_guard l(mu_);
    return calls_;
  }

 private:
  std::mutex mu_;
  std::deque<Perception> perceive_;
  std::deque<Result<Perception>> refine_;
  std::vector<BackendCall> calls_;
};

/// Delegates to a real MemoryBackend; `stm_down` / `ltm_down` make the
/// corresponding calls fail with UNAVAILABLE as an unreachable service would
/// (`ltm_down` covers the fitted-model calls too).
class SwitchableMemory final : public memory::MemoryBackend {
 public:
  explicit SwitchableMemory(std::shared_ptr<memory::MemoryBackend> inner) : inner_(std::move(inner)) {}
  bool stm_down = false;
  bool ltm_down = false;

  Status AppendStm(const std::string& s, const StmEntry& e, const memory::CallOptions& o) override {
    if (stm_down) return Unavailable("memory service unreachable");
    return inner_->AppendStm(s, e, o);
  }
  Result<StmContext> GetStmContext(const std::string& s, std::optional<double> t,
                                   const memory::CallOptions& o) override {
    if (stm_down) return Unavailable("memory service unreachable");
    return inner_->GetStmContext(s, t, o);
  }
  Result<bool> ClearSession(const std::string& s, const memory::CallOptions& o) override {
    return inner_->ClearSession(s, o);
  }
  Result<std::vector<memory::SessionSummary>> ListSessions(const memory::CallOptions& o) override {
    return inner_->ListSessions(o);
  }
  Result<std::string> AddLtmEvent(const LtmEvent& e, const memory::CallOptions& o) override {
    if (ltm_down) return Unavailable("memory service unreachable");
    return inner_->AddLtmEvent(e, o);
  }
  Result<std::vector<std::string>> AddLtmEvents(const std::vector<LtmEvent>& e,
                                                const memory::CallOptions& o) override {
    return inner_->AddLtmEvents(e, o);
  }
  Result<std::vector<LtmHit>> QueryLtm(const LtmQuery& q, const memory::CallOptions& o) override {
    if (ltm_down) return Unavailable("memory service unreachable");
    return inner_->QueryLtm(q, o);
  }
  Result<memory::MaintenanceReport> RunMaintenance(std::optional<double> t, const std::string& ns,
                                                   const memory::CallOptions& o) override {
    return inner_->RunMaintenance(t, ns, o);
  }
  Result<std::vector<memory::NamespaceStats>> GetLtmStats(const std::string& ns,
                                                          const memory::CallOptions& o) override {
    return inner_->GetLtmStats(ns, o);
  }
  Status DeleteLtmEvent(const std::string& id, const memory::CallOptions& o) override {
    return inner_->DeleteLtmEvent(id, o);
  }
  Result<LtmEvent> LabelLtmEvent(const std::string& id, Mode m, const memory::CallOptions& o) override {
    return inner_->LabelLtmEvent(id, m, o);
  }
  Result<LtmEvent> GetLtmEvent(const std::string& id, const memory::CallOptions& o) override {
    return inner_->GetLtmEvent(id, o);
  }
  Result<StoredModel> PutModel(const StoredModel& m, const memory::CallOptions& o) override {
    if (ltm_down) return Unavailable("memory service unreachable");
    return inner_->PutModel(m, o);
  }
  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind, const memory::CallOptions& o) override {
    if (ltm_down) return Unavailable("memory service unreachable");
    return inner_->GetModel(ns, kind, o);
  }
  bool Reachable() override { return !stm_down && !ltm_down; }

 private:
  std::shared_ptr<memory::MemoryBackend> inner_;
};

/// A temp directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("locomem_agent_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

inline std::shared_ptr<memory::EmbeddedMemory> OpenMemory(const std::string& db_path) {
  memory::EmbeddedMemoryConfig cfg;
  cfg.db_path = db_path;
  auto m = memory::EmbeddedMemory::Open(cfg);
  if (!m.ok()) return nullptr;
  return std::shared_ptr<memory::EmbeddedMemory>(std::move(m).value());
}

/// A valid perception with the given mode and scores.
inline Perception P(Mode mode, double confidence, double vagueness, double discrepancy,
                    double importance = 0.6, const std::string& summary = "") {
  Perception p;
  p.mode = mode;
  p.chain_of_thought = "scripted";
  p.scores = {confidence, vagueness, discrepancy, importance};
  p.environment = "construction";
  p.primary_object = "ladder";
  p.spatial_relationship = "ahead";
  p.short_summary = summary.empty() ? std::string("summary of ") + std::string(ModeName(mode)) : summary;
  return p;
}

}  // namespace locomem::agent::testing
