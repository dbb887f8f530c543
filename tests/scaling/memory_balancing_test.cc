// The prediction -> memory channel over several memory replicas, with gRPC's
// own machinery (remote_memory.h): target URIs get round_robin with
// client-side health checking through the service config, a plain
// "host:port" keeps gRPC's defaults. Two real gRPC servers on loopback stand
// in for the replicas here (counting the calls each one serves, with the same
// default health service as locomem-memory); memory_replicas_test.cc does it
// with the real binaries.
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "locomem/service/remote_memory.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "support/process.h"

namespace locomem::service {
namespace {

TEST(MemoryTarget, PlainHostPortKeepsGrpcDefaultsAndUrisGetRoundRobinWithHealthChecks) {
  EXPECT_FALSE(IsGrpcTargetUri("memory:50051"));
  EXPECT_FALSE(IsGrpcTargetUri("localhost:50051"));
  EXPECT_TRUE(IsGrpcTargetUri("dns:///memory:50051"));
  EXPECT_TRUE(IsGrpcTargetUri("ipv4:127.0.0.1:1,127.0.0.1:2"));
  EXPECT_EQ(MemoryChannelServiceConfig("memory:50051", ""), "");
  const std::string rr = MemoryChannelServiceConfig("dns:///memory:50051", "");
  EXPECT_NE(rr.find("round_robin"), std::string::npos) << rr;
  EXPECT_NE(rr.find(R"("healthCheckConfig":{"serviceName":"locomem.v1.MemoryService"})"), std::string::npos);
  EXPECT_NE(MemoryChannelServiceConfig("memory:50051", "round_robin").find("round_robin"), std::string::npos);
  EXPECT_NE(MemoryChannelServiceConfig("ipv4:127.0.0.1:1", "pick_first").find("pick_first"),
            std::string::npos);

  EXPECT_TRUE(ValidateMemoryTarget("memory:50051", "").ok());
  EXPECT_TRUE(ValidateMemoryTarget("[::1]:50051", "").ok());
  EXPECT_TRUE(ValidateMemoryTarget("dns:///memory:50051", "round_robin").ok());
  EXPECT_TRUE(ValidateMemoryTarget("ipv4:127.0.0.1:1,127.0.0.1:2", "").ok());
  EXPECT_EQ(ValidateMemoryTarget("nowhere", "").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateMemoryTarget("memory:http", "").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateMemoryTarget("memory:0", "").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateMemoryTarget("dns:///", "").code(), StatusCode::kInvalidArgument);
  const Status policy = ValidateMemoryTarget("memory:50051", "least_request");
  EXPECT_EQ(policy.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(policy.message().find("least_request"), std::string::npos) << policy.ToString();
}

// A memory replica that only counts the ListSessions calls it serves.
class CountingMemory final : public v1::MemoryService::Service {
 public:
  grpc::Status ListSessions(grpc::ServerContext*, const v1::ListSessionsRequest*,
                            v1::ListSessionsResponse*) override {
    calls_.fetch_add(1);
    return grpc::Status::OK;
  }
  int calls() const { return calls_.load(); }

 private:
  std::atomic<int> calls_{0};
};

struct Replica {
  CountingMemory service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;

  Replica() {
    grpc::EnableDefaultHealthCheckService(true);  // what locomem-memory serves
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&service);
    server = builder.BuildAndStart();
    SetServing(true);  // locomem-memory registers its service name SERVING once open
  }
  void SetServing(bool serving) const {
    server->GetHealthCheckService()->SetServingStatus("locomem.v1.MemoryService", serving);
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port); }
  ~Replica() { server->Shutdown(std::chrono::system_clock::now()); }
};

std::unique_ptr<RemoteMemory> Connect(const std::string& target, const std::string& load_balancing = "") {
  RemoteMemoryOptions o;
  o.target = target;
  o.load_balancing = load_balancing;
  o.default_timeout = std::chrono::seconds(10);
  return std::make_unique<RemoteMemory>(o);
}

TEST(MemoryBalancing, RoundRobinSpreadsCallsAndSkipsAReplicaThatIsNotServing) {
  Replica a;
  Replica b;
  ASSERT_TRUE(a.server && b.server && a.port > 0 && b.port > 0);
  auto remote = Connect("ipv4:" + a.address() + "," + b.address());
  // Both subchannels READY (the first calls may all go to the first one up)...
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        auto r = remote->ListSessions();
        EXPECT_TRUE(r.ok()) << r.status().ToString();
        return !r.ok() || (a.service.calls() > 0 && b.service.calls() > 0);
      },
      std::chrono::seconds(10)));
  // ... then round_robin picks each in turn.
  const int a0 = a.service.calls();
  const int b0 = b.service.calls();
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(remote->ListSessions().ok());
  EXPECT_EQ(a.service.calls() - a0, 10);
  EXPECT_EQ(b.service.calls() - b0, 10);

  // Health checking (healthCheckConfig): A says NOT_SERVING -> only B gets calls.
  a.SetServing(false);
  const int a_before = a.service.calls();
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        const int before = a.service.calls();
        for (int i = 0; i < 4; ++i)
          if (!remote->ListSessions().ok()) return false;
        return a.service.calls() == before;
      },
      std::chrono::seconds(10)))
      << "calls still reach the replica that is NOT_SERVING";
  const int a_out = a.service.calls();
  const int b_out = b.service.calls();
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(remote->ListSessions().ok());
  EXPECT_EQ(a.service.calls(), a_out);
  EXPECT_EQ(b.service.calls(), b_out + 20);
  EXPECT_GE(a_out, a_before);

  // SERVING again: back in the rotation.
  a.SetServing(true);
  EXPECT_TRUE(locomem::testing::WaitUntil(
      [&] {
        (void)remote->ListSessions();
        return a.service.calls() > a_out;
      },
      std::chrono::seconds(10)));
}

TEST(MemoryBalancing, AStoppedReplicaLeavesTheRotationAndThePlainAddressStillWorks) {
  auto a = std::make_unique<Replica>();
  Replica b;
  auto remote = Connect("ipv4:" + a->address() + "," + b.address());
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(remote->ListSessions().ok());
  EXPECT_GT(a->service.calls(), 0);
  a.reset();  // the replica's server is gone (connections closed)
  // Calls fail over to B once the channel has seen A's connection close.
  ASSERT_TRUE(locomem::testing::WaitUntil(
      [&] {
        for (int i = 0; i < 4; ++i)
          if (!remote->ListSessions().ok()) return false;
        return true;
      },
      std::chrono::seconds(10)));
  const int b_calls = b.service.calls();
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(remote->ListSessions().ok());
  EXPECT_EQ(b.service.calls(), b_calls + 10);
  EXPECT_TRUE(remote->Reachable());

  // A plain HOST:PORT: gRPC's default (pick_first), unchanged.
  auto plain = Connect(b.address());
  EXPECT_TRUE(plain->ListSessions().ok());
  EXPECT_TRUE(plain->Reachable());
  EXPECT_EQ(b.service.calls(), b_calls + 11);
}

TEST(MemoryBalancing, PickFirstKeepsEveryCallOnOneReplicaAndFailsOverToTheNext) {
  auto a = std::make_unique<Replica>();
  Replica b;
  auto remote = Connect("ipv4:" + a->address() + "," + b.address(), "pick_first");
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(remote->ListSessions().ok());
  EXPECT_EQ(a->service.calls(), 10);
  EXPECT_EQ(b.service.calls(), 0);
  a.reset();
  ASSERT_TRUE(
      locomem::testing::WaitUntil([&] { return remote->ListSessions().ok(); }, std::chrono::seconds(10)));
  const int b_calls = b.service.calls();
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(remote->ListSessions().ok());
  EXPECT_EQ(b.service.calls(), b_calls + 5);
}

}  // namespace
}  // namespace locomem::service
