// Starts the real locomem-memory binary on a free loopback port for a test.
#pragma once

#include <grpcpp/grpcpp.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "locomem/v1/memory.grpc.pb.h"
#include "support/process.h"

namespace locomem::memory::testing {

class MemoryServer {
 public:
  struct Options {
    std::string db;
    std::vector<std::string> extra_args;
    std::map<std::string, std::string> env;
    std::string log_file;  ///< default: <db>.log
  };

  /// Launches and waits (generously) until health is SERVING; retries on a new
  /// port if the first one was taken. nullptr with *error on failure.
  static std::unique_ptr<MemoryServer> Start(const Options& options, std::string* error);

  const std::string& address() const { return address_; }
  locomem::testing::ChildProcess& process() { return *process_; }
  std::unique_ptr<v1::MemoryService::Stub> Stub() const;
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }

 private:
  std::string address_;
  std::unique_ptr<locomem::testing::ChildProcess> process_;
  std::shared_ptr<grpc::Channel> channel_;
};

/// A ClientContext deadline `seconds` from now.
void SetDeadline(grpc::ClientContext* ctx, double seconds = 10.0);

}  // namespace locomem::memory::testing
