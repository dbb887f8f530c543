// Starts the real locomem-memory binary on a free loopback port for a test.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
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

/// An event of namespace "site" with random 64-d text and image embeddings
/// (a ladder descent, importance 0.7, timestamp 1).
v1::LtmEvent SiteEvent(std::mt19937& rng, const std::string& id);

/// Writer threads adding events to a server (AddLtmEvents, `batch` events per
/// call, `make(rng, id)` builds each) until Stop(), recording every id the
/// server acknowledged. A writer gives up after 4 failed calls (the server is gone).
class AckedWriters {
 public:
  using MakeEvent = std::function<v1::LtmEvent(std::mt19937&, const std::string&)>;
  /// `id_prefix` starts every event id (distinct runs on one database).
  AckedWriters(const MemoryServer& server, int threads, int batch, MakeEvent make,
               std::string id_prefix = "");
  ~AckedWriters() { Stop(); }
  /// Waits until at least `n` adds were acknowledged (false after 120 s).
  bool WaitFor(std::size_t n);
  /// Stops and joins the writers.
  void Stop();
  std::vector<std::string> ids();

 private:
  std::mutex mu_;
  std::vector<std::string> acked_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

/// A ClientContext deadline `seconds` from now.
void SetDeadline(grpc::ClientContext* ctx, double seconds = 10.0);

}  // namespace locomem::memory::testing
