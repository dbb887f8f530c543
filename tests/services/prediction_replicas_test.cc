// Two locomem-prediction replicas in front of shared memory (all real
// binaries): a session whose replica is killed (SIGKILL) goes on on the other
// with its STM and its clarity cycle; events of one session alternating
// between replicas, or racing on both, end in STM in capture order. Over
// PostgreSQL the same holds with two memory replicas, one per prediction
// replica (`stm.store: postgres`, `ltm.store: postgres`), and the decision
// records of both memory replicas' writers form one chain in PostgreSQL.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "locomem/v1/decisions.grpc.pb.h"
#include "prediction_test_util.h"
#include "support/ports.h"
#include "support/postgres_server.h"

namespace locomem::testing {
namespace {

/// A locomem-memory on a free port, waiting until it answers health.
struct MemoryProcess {
  std::unique_ptr<ChildProcess> process;
  std::string address;
};

MemoryProcess StartMemory(const std::string& dir, const std::string& name,
                          const std::string& config_yaml = "",
                          const std::map<std::string, std::string>& env = {}) {
  MemoryProcess m;
  ChildProcess::Options o;
  o.path = BinaryPath("services/memory/locomem-memory");
  const int port = PickFreePort();
  m.address = LoopbackAddress(port);
  o.args = {"--listen", m.address, "--db", dir + "/" + name + ".db"};
  if (!config_yaml.empty()) {
    const std::string config = dir + "/" + name + ".yaml";
    std::ofstream(config) << config_yaml;
    o.args.insert(o.args.end(), {"--config", config});
  }
  o.env = env;
  o.log_file = dir + "/" + name + ".log";
  std::string error;
  m.process = ChildProcess::Start(o, &error);
  EXPECT_NE(m.process, nullptr) << error;
  EXPECT_TRUE(WaitUntil([&] { return HealthStatus(m.address) == "SERVING"; }, std::chrono::seconds(30)))
      << (m.process ? m.process->Log() : "");
  return m;
}

std::unique_ptr<PredictionServer> StartPrediction(const std::string& memory_address) {
  PredictionServer::Options o;
  o.memory = memory_address;
  return PredictionServer::Start(o);
}

/// One Predict; the status and the result.
std::pair<grpc::Status, v1::PredictResult> Predict(PredictionServer& server, const std::string& session,
                                                   double t, Mode mode = Mode::kLevelGround) {
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(60));
  v1::PredictResult res;
  const auto s = stub->Predict(&ctx, MakeRequest(session, t, "I'm walking forward on the slab", mode), &res);
  return {s, res};
}

std::vector<double> StmTimes(PredictionServer& server, const std::string& session) {
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::GetSessionRequest req;
  req.set_session_id(session);
  v1::GetSessionResponse resp;
  const auto s = stub->GetSession(&ctx, req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  std::vector<double> out;
  for (const auto& e : resp.entries()) out.push_back(e.timestamp());
  return out;
}

/// The clarity threshold of a session's n-th event (0-based) under the
/// shipped defaults: min(0.75, 0.35 + 0.01 n) (docs/METHOD.md).
double ThresholdOfEvent(int n) {
  return std::min(0.75, 0.35 + 0.01 * n);
}

/// Sends events 0..n-1 of one session alternately to `a` and `b`, in turn,
/// and checks that each event sees its predecessors' cycles.
void Alternate(PredictionServer& a, PredictionServer& b, const std::string& session, int n) {
  for (int i = 0; i < n; ++i) {
    PredictionServer& replica = i % 2 == 0 ? a : b;
    auto [status, res] = Predict(replica, session, 100.0 + i);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_NEAR(res.threshold(), ThresholdOfEvent(i), 1e-9) << "event " << i << " of " << session;
  }
}

void ExpectCaptureOrder(const std::vector<double>& newest_first, std::size_t expected) {
  EXPECT_EQ(newest_first.size(), expected);
  for (std::size_t i = 1; i < newest_first.size(); ++i) {
    EXPECT_GT(newest_first[i - 1], newest_first[i]) << "STM out of capture order at " << i;
  }
}

TEST(PredictionReplicas, AKilledReplicasSessionsGoOnOnTheOtherWithTheirStmAndCycle) {
  const std::string dir = MakeTempDir("locomem-replicas");
  auto memory = StartMemory(dir, "memory");
  auto a = StartPrediction(memory.address);
  auto b = StartPrediction(memory.address);
  ASSERT_TRUE(memory.process && a && b);
  const std::vector<std::string> sessions{"worker-1", "worker-2", "worker-3", "worker-4"};
  for (const auto& s : sessions) {
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(Predict(*a, s, 10.0 + i).first.ok());
  }
  a->process().Kill();
  for (const auto& s : sessions) {
    auto [status, res] = Predict(*b, s, 13.0);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_FALSE(res.degraded());
    // The three events A answered are this one's STM and its cycles.
    EXPECT_NEAR(res.threshold(), ThresholdOfEvent(3), 1e-9) << s;
    EXPECT_EQ(StmTimes(*b, s), (std::vector<double>{13.0, 12.0, 11.0, 10.0})) << s;
  }
}

TEST(PredictionReplicas, OneSessionsEventsOnBothReplicasEndInCaptureOrder) {
  const std::string dir = MakeTempDir("locomem-replicas");
  auto memory = StartMemory(dir, "memory");
  auto a = StartPrediction(memory.address);
  auto b = StartPrediction(memory.address);
  ASSERT_TRUE(memory.process && a && b);
  Alternate(*a, *b, "alternating", 8);
  ExpectCaptureOrder(StmTimes(*a, "alternating"), 8);

  // Racing: each pair of consecutive events goes to both replicas at once.
  // An event that loses the race to a later one is refused
  // (FAILED_PRECONDITION), never stored out of order.
  std::atomic<int> accepted{0};
  std::atomic<int> unexpected{0};
  auto send = [&](PredictionServer* replica, double t) {
    auto [status, res] = Predict(*replica, "racing", t);
    if (status.ok()) {
      ++accepted;
    } else if (status.error_code() != grpc::StatusCode::FAILED_PRECONDITION) {
      ++unexpected;
      ADD_FAILURE() << status.error_message();
    }
  };
  for (int pair = 0; pair < 10; ++pair) {
    std::thread first(send, a.get(), 200.0 + 2 * pair);
    std::thread second(send, b.get(), 201.0 + 2 * pair);
    first.join();
    second.join();
  }
  EXPECT_EQ(unexpected.load(), 0);
  EXPECT_GE(accepted.load(), 10);
  ExpectCaptureOrder(StmTimes(*b, "racing"), static_cast<std::size_t>(accepted.load()));
}

class PredictionReplicasOverPostgres : public PostgresTest {
 protected:
  /// `locomem decisions --postgres DSN verify`, run to its end.
  static ChildRun VerifyDecisions(const std::string& dir, const std::string& dsn) {
    return RunToExit(ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"),
                                                    {"decisions", "--postgres", dsn, "verify"}),
                     dir + "/verify", std::chrono::seconds(60));
  }
  /// The event ids of the service's records (DecisionService, access control off), in commit order.
  static std::vector<std::string> Records(PredictionServer& server) {
    auto stub = v1::DecisionService::NewStub(server.Channel());
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    v1::ListDecisionsRequest req;
    req.set_page_size(100);
    v1::ListDecisionsResponse resp;
    const grpc::Status s = stub->ListDecisions(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    std::vector<std::string> ids;
    for (const auto& d : resp.decisions()) ids.push_back(d.event_id());
    return ids;
  }
};

TEST_F(PredictionReplicasOverPostgres, TwoMemoryReplicasShareEachSessionsStm) {
  const std::string dsn = FreshDatabase();
  const std::string dir = MakeTempDir("locomem-replicas-pg");
  const std::string config = "stm:\n  store: postgres\nltm:\n  store: postgres\n";
  auto memory_a = StartMemory(dir, "memory-a", config, {{"LOCOMEM_PG_DSN", dsn}});
  auto memory_b = StartMemory(dir, "memory-b", config, {{"LOCOMEM_PG_DSN", dsn}});
  ASSERT_TRUE(memory_a.process && memory_b.process);
  auto a = StartPrediction(memory_a.address);
  auto b = StartPrediction(memory_b.address);
  ASSERT_TRUE(a && b);
  Alternate(*a, *b, "across-sites", 6);
  ExpectCaptureOrder(StmTimes(*b, "across-sites"), 6);

  // Memory replica A dies with prediction replica A: the session goes on on
  // B's pair with everything it had.
  memory_a.process->Kill();
  a->process().Kill();
  auto [status, res] = Predict(*b, "across-sites", 106.0);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_FALSE(res.degraded());
  EXPECT_NEAR(res.threshold(), ThresholdOfEvent(6), 1e-9);
  ExpectCaptureOrder(StmTimes(*b, "across-sites"), 7);
  // Both memory replicas chained the records of their predictions into one
  // namespace of the shared database: one intact chain of all seven.
  EXPECT_EQ(Records(*b).size(), 7u);
  const ChildRun verified = VerifyDecisions(dir, dsn);
  EXPECT_EQ(verified.code, 0) << verified.out << verified.err;
  EXPECT_NE(verified.out.find("OK: 7 records in 1 namespaces"), std::string::npos) << verified.out;
}

TEST_F(PredictionReplicasOverPostgres, AnEmbeddedMemoryOverPostgresAnswersAndCarriesTheCycle) {
  // The decision records go to PostgreSQL with their events, and the
  // service reads them back from there.
  const std::string dsn = FreshDatabase();
  const std::string dir = MakeTempDir("locomem-embedded-pg");
  const std::string config = dir + "/prediction.yaml";
  std::ofstream(config) << "memory:\n  stm:\n    store: postgres\n  ltm:\n    store: postgres\n";
  PredictionServer::Options o;
  o.extra_args = {"--config", config};
  o.env["LOCOMEM_PG_DSN"] = dsn;
  auto server = PredictionServer::Start(o);
  ASSERT_NE(server, nullptr);
  std::vector<std::string> answered;
  for (int i = 0; i < 3; ++i) {
    auto [status, res] = Predict(*server, "embedded-pg", 50.0 + i);
    ASSERT_TRUE(status.ok()) << status.error_message() << "\n" << server->process().Log();
    EXPECT_FALSE(res.degraded());
    EXPECT_NEAR(res.threshold(), ThresholdOfEvent(i), 1e-9);
    answered.push_back(res.event_id());
  }
  EXPECT_EQ(Records(*server), answered);
  const ChildRun verified = VerifyDecisions(dir, dsn);
  EXPECT_EQ(verified.code, 0) << verified.out << verified.err;
  EXPECT_NE(verified.out.find("OK: 3 records in 1 namespaces"), std::string::npos) << verified.out;
}

}  // namespace
}  // namespace locomem::testing
