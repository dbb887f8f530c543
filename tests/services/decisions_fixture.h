// The fixture of the decision-record tests: the real locomem-prediction on
// loopback with a gateway token, predictions over gRPC, and the real
// `locomem decisions` run against the service's database file.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "locomem/digest.h"
#include "prediction_test_util.h"
#include "support/process.h"

namespace locomem::testing {

inline constexpr char kGatewayToken[] = "decisions-gateway-token-0123456789";

struct CliRun {
  int code = -1;
  std::string out;
};

class DecisionsServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer(""); }

  /// The service, with `decisions_yaml` (the `decisions:` section) when not empty.
  void StartServer(const std::string& decisions_yaml) {
    PredictionServer::Options o;
    o.env["LOCOMEM_API_TOKENS"] = std::string("gw-a:gateway:") + kGatewayToken;
    if (!decisions_yaml.empty()) {
      config_dir_ = MakeTempDir("locomem-decisions-config");
      const std::string config = config_dir_ + "/prediction.yaml";
      std::ofstream(config) << "decisions:\n" << decisions_yaml;
      o.extra_args = {"--config", config};
    }
    server_ = PredictionServer::Start(o);
    ASSERT_NE(server_, nullptr);
    db_ = server_->dir() + "/prediction.db";
  }

  /// One prediction over gRPC as the gateway; returns its event id.
  std::string Predict(const std::string& session, double t, const std::string& command, Mode mode) {
    auto stub = server_->Stub();
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(30));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kGatewayToken);
    v1::PredictRequest req = MakeRequest(session, t, command, mode);
    last_grid_sha256_ = Sha256Hex(req.grid());
    last_grid_ = req.grid();
    v1::PredictResult res;
    const grpc::Status s = stub->Predict(&ctx, req, &res);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return res.event_id();
  }

  CliRun Cli(const std::vector<std::string>& args) {
    ChildProcess::Options o;
    o.path = BinaryPath("clients/cli/locomem");
    o.args = {"decisions", "--db", db_};
    o.args.insert(o.args.end(), args.begin(), args.end());
    const std::string out_file = server_->dir() + "/cli" + std::to_string(runs_) + ".out";
    o.stdout_file = out_file;
    o.log_file = server_->dir() + "/cli" + std::to_string(runs_++) + ".err";
    std::string err;
    auto child = ChildProcess::Start(o, &err);
    CliRun run;
    if (!child) {
      ADD_FAILURE() << err;
      return run;
    }
    run.code = child->Wait(std::chrono::seconds(60)).value_or(-1);
    std::ifstream in(out_file);
    std::stringstream ss;
    ss << in.rdbuf();
    run.out = ss.str();
    if (run.code != 0) run.out += child->Log();
    return run;
  }

  std::unique_ptr<PredictionServer> server_;
  std::string db_;
  std::string last_grid_sha256_;  ///< of the grid bytes the last Predict sent
  std::string last_grid_;         ///< those bytes
  std::string config_dir_;
  int runs_ = 0;
};

}  // namespace locomem::testing
