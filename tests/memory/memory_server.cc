#include "memory_server.h"

#include "support/ports.h"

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

void SetDeadline(grpc::ClientContext* ctx, double seconds) {
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000)));
}

}  // namespace locomem::memory::testing
