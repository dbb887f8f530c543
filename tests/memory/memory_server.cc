#include "memory_server.h"

#include "support/ports.h"
#include "test_util.h"

namespace locomem::memory::testing {

std::unique_ptr<MemoryServer> MemoryServer::Start(const Options& options, std::string* error) {
  using locomem::testing::ChildProcess;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const int port = locomem::testing::PickFreePort();
    auto server = std::make_unique<MemoryServer>();
    server->address_ = locomem::testing::LoopbackAddress(port);
    ChildProcess::Options po;
    po.path = locomem::testing::BinaryPath("services/memory/locomem-memory");
    po.args = {"--listen", server->address_, "--db", options.db};
    po.args.insert(po.args.end(), options.extra_args.begin(), options.extra_args.end());
    po.env = options.env;
    po.log_file = options.log_file.empty() ? options.db + ".log" : options.log_file;
    server->process_ = ChildProcess::Start(po, error);
    if (!server->process_) return nullptr;
    const bool serving = locomem::testing::WaitUntil(
        [&] {
          return !server->process_->Running() ||
                 locomem::testing::WaitForGrpcServing(server->address_, std::chrono::milliseconds(200));
        },
        std::chrono::seconds(60));
    if (serving && server->process_->Running()) {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
      server->channel_ =
          grpc::CreateCustomChannel(server->address_, grpc::InsecureChannelCredentials(), args);
      return server;
    }
    if (server->process_->Running()) {
      if (error) *error = "locomem-memory did not become SERVING within 60 s:\n" + server->process_->Log();
      return nullptr;
    }
    const std::string log = server->process_->Log();
    if (error) *error = "locomem-memory exited during start-up:\n" + log;
    // Only a port collision is worth another attempt.
    if (log.find("cannot listen") == std::string::npos) return nullptr;
  }
  return nullptr;
}

std::unique_ptr<v1::MemoryService::Stub> MemoryServer::Stub() const {
  return v1::MemoryService::NewStub(channel_);
}

v1::LtmEvent SiteEvent(std::mt19937& rng, const std::string& id) {
  v1::LtmEvent e;
  e.set_id(id);
  e.set_namespace_("site");
  for (float x : RandomVector(rng, 64)) e.add_text_embedding(x);
  for (float x : RandomVector(rng, 64)) e.add_image_embedding(x);
  e.set_mode(v1::VERTICAL_LADDER_DOWN_CLIMBING);
  e.mutable_scores()->set_importance(0.7);
  e.set_timestamp(1.0);
  return e;
}

AckedWriters::AckedWriters(const MemoryServer& server, int threads, int batch, MakeEvent make,
                           std::string id_prefix) {
  for (int w = 0; w < threads; ++w) {
    threads_.emplace_back([this, &server, w, batch, make, id_prefix] {
      auto stub = server.Stub();
      std::mt19937 rng(static_cast<unsigned>(w + 1));
      int failures = 0;
      for (int n = 0; !stop_; ++n) {
        grpc::ClientContext ctx;
        SetDeadline(&ctx, 5.0);
        v1::AddLtmEventsRequest req;
        for (int b = 0; b < batch; ++b)
          *req.add_events() = make(
              rng, id_prefix + "w" + std::to_string(w) + "-" + std::to_string(n) + "-" + std::to_string(b));
        v1::AddLtmEventsResponse resp;
        if (stub->AddLtmEvents(&ctx, req, &resp).ok()) {
          std::lock_guard lock(mu_);
          for (const auto& id : resp.ids()) acked_.push_back(id);
        } else if (++failures > 3) {
          return;
        }
      }
    });
  }
}

bool AckedWriters::WaitFor(std::size_t n) {
  return locomem::testing::WaitUntil(
      [&] {
        std::lock_guard lock(mu_);
        return acked_.size() >= n;
      },
      std::chrono::seconds(120));
}

void AckedWriters::Stop() {
  stop_ = true;
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
}

std::vector<std::string> AckedWriters::ids() {
  std::lock_guard lock(mu_);
  return acked_;
}

void SetDeadline(grpc::ClientContext* ctx, double seconds) {
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000)));
}

}  // namespace locomem::memory::testing
