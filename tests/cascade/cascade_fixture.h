// Shared setup of the cascade tests: the real local backend and pipeline
// over a real EmbeddedMemory (temp SQLite), the real openai backend against
// the fake OpenAI-compatible server, and a listener that records the order
// in which answers arrive.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "locomem/agent/agent_factory.h"
#include "locomem/agent/cascade/cascade_coordinator.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/local/local_backend.h"
#include "locomem/agent/openai_backend.h"
#include "locomem/memory/embedded_memory.h"
#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent::cascade::testing {

using locomem::testing::FakeOpenAiServer;
using locomem::testing::FakeReply;
using namespace std::chrono_literals;

/// A temp directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("locomem_cascade_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// One delivered answer: (event id, revision number, the revision if any).
struct Delivery {
  std::string event_id;
  std::string session_id;
  std::uint32_t revision = 0;
  std::optional<Revision> rev;
  std::optional<ProvisionalAnswer> provisional;
};

/// Records provisional answers and revisions in arrival order.
class Recorder {
 public:
  CascadeListener Listener() {
    CascadeListener l;
    l.on_provisional = [this](const ProvisionalAnswer& a) {
      std::lock_guard lock(mu_);
      Delivery d;
      d.event_id = a.result.event_id;
      d.session_id = a.result.session_id;
      d.provisional = a;
      log_.push_back(std::move(d));
      cv_.notify_all();
    };
    l.on_revision = [this](const Revision& r) {
      std::lock_guard lock(mu_);
      Delivery d;
      d.event_id = r.event_id;
      d.session_id = r.session_id;
      d.revision = r.revision;
      d.rev = r;
      log_.push_back(std::move(d));
      cv_.notify_all();
    };
    return l;
  }
  std::vector<Delivery> log() {
    std::lock_guard lock(mu_);
    return log_;
  }
  std::optional<Revision> RevisionOf(const std::string& event_id) {
    std::lock_guard lock(mu_);
    for (const auto& d : log_)
      if (d.event_id == event_id && d.rev) return d.rev;
    return std::nullopt;
  }
  bool WaitForRevisions(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, timeout, [&] {
      std::size_t k = 0;
      for (const auto& d : log_) k += d.rev.has_value();
      return k >= n;
    });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Delivery> log_;
};

/// The cascade over real components; the LLM is the fake server.
struct CascadeRig {
  explicit CascadeRig(CascadeConfig cc, Condition condition = Condition::kStmLtm, bool with_llm = true) {
    memory::EmbeddedMemoryConfig mc;
    mc.db_path = dir.file("memory.sqlite");
    auto m = memory::EmbeddedMemory::Open(mc);
    EXPECT_TRUE(m.ok()) << m.status().ToString();
    if (m.ok()) memory = std::shared_ptr<memory::EmbeddedMemory>(std::move(m).value());
    local::LocalBackendConfig lc;
    lc.use_visual =
        false;  // answers follow the command only: the tests choose routine/safety events by words
    PipelineConfig pc;
    pc.condition = condition;
    pipeline =
        std::make_shared<Pipeline>(pc, local::MakeLocalBackend(lc), std::make_shared<HashedTextEmbedder>(),
                                   std::make_shared<ImageDescriptorEmbedder>(), memory);
    std::shared_ptr<PerceptionBackend> llm;
    if (with_llm) {
      OpenAiConfig oc;
      oc.base_url = server.base_url();
      oc.max_attempts = 1;
      oc.repair_attempts = 0;
      oc.timeout = 20000ms;
      auto b = MakeOpenAiBackend(oc);
      EXPECT_TRUE(b.ok()) << b.status().ToString();
      if (b.ok()) llm = *b;
    }
    cascade = std::make_unique<CascadeCoordinator>(cc, pipeline, llm);
  }
  ~CascadeRig() {
    if (cascade) cascade->Shutdown();
  }

  static Event Ev(const std::string& session, double t, const std::string& command, int seed = 0) {
    Event e;
    e.session_id = session;
    e.timestamp = t;
    e.command = command;
    e.frames = agent::testing::SyntheticFrames(seed);
    return e;
  }

  /// Every chat call answers `mode` after `delay`.
  void LlmAnswers(const std::string& mode, std::chrono::milliseconds delay, double confidence = 0.9) {
    FakeReply r = FakeOpenAiServer::ChatJson(FakeOpenAiServer::Perception(mode, confidence, 0.1, 0.1, 0.6));
    r.delay = delay;
    server.SetDefault(r);
  }

  TempDir dir;
  FakeOpenAiServer server;
  std::shared_ptr<memory::EmbeddedMemory> memory;
  std::shared_ptr<Pipeline> pipeline;
  std::unique_ptr<CascadeCoordinator> cascade;
};

inline CascadeConfig Config(LlmPolicy policy = LlmPolicy::kAlways) {
  CascadeConfig c;
  c.policy = policy;
  c.llm_deadline = 30000ms;
  return c;
}

}  // namespace locomem::agent::cascade::testing
