// Fitted models over the real locomem-memory: the RemoteMemory round trip,
// the wire refusals, and `locomem memory model show` against the service
// (--target) and a database file (--db).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "locomem/memory/embedded_memory.h"
#include "locomem/service/remote_memory.h"
#include "memory_server.h"
#include "support/process.h"
#include "test_util.h"

namespace locomem::memory::testing {
namespace {

using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

constexpr char kBody[] = R"({"weights":[0.5,0.25],"bias":-1})";  // SHA-256 6ca9fbd80414...

StoredModel Model(const std::string& ns, const std::string& body, const std::string& description = "") {
  StoredModel m;
  m.ns = ns;
  m.body = body;
  m.description = description;
  return m;
}

std::unique_ptr<service::RemoteMemory> Connect(const MemoryServer& server) {
  service::RemoteMemoryOptions options;
  options.target = server.address();
  options.default_timeout = std::chrono::seconds(10);
  return std::make_unique<service::RemoteMemory>(options);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int code = -1;
  std::string out;  ///< stdout
  std::string log;  ///< stderr
};

CliRun RunCli(const TempDir& dir, const std::vector<std::string>& args) {
  static int run = 0;
  const std::string base = dir.File("cli-" + std::to_string(run++));
  ChildProcess::Options o =
      ChildProcess::Options::Command(BinaryPath("clients/cli/locomem"), args, base + ".err");
  o.stdout_file = base + ".out";
  std::string error;
  auto child = ChildProcess::Start(o, &error);
  CliRun r;
  if (!child) {
    ADD_FAILURE() << error;
    return r;
  }
  r.code = child->Wait(std::chrono::seconds(60)).value_or(-1);
  r.out = ReadFile(o.stdout_file);
  r.log = ReadFile(o.log_file);
  return r;
}

TEST(MemoryModelsService, RoundTripThroughRemoteMemoryAndRestart) {
  TempDir dir;
  MemoryServer::Options o;
  o.db = dir.File("memory.db");
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;
  auto remote = Connect(*server);

  auto none = remote->GetModel("site-a", ModelKind::kFusion);
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound) << none.status().ToString();

  auto first = remote->PutModel(Model("site-a", R"({"weights":[1]})"));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->version, 1);
  const std::string big(900 * 1024, 'w');  // a large body, below the 1 MiB limit
  auto second = remote->PutModel(Model("site-a", std::string(kBody), "fitted on 113 labelled events"));
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(second->version, 2);
  EXPECT_EQ(second->id, "fusion-v2-6ca9fbd80414");
  EXPECT_EQ(second->body, kBody);
  EXPECT_EQ(second->ns, "site-a");
  EXPECT_GT(second->created_at, 1.7e9);

  auto got = remote->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->version, 2);
  EXPECT_EQ(got->id, second->id);
  EXPECT_EQ(got->body, kBody);
  EXPECT_EQ(got->description, "fitted on 113 labelled events");
  EXPECT_DOUBLE_EQ(got->created_at, second->created_at);
  EXPECT_EQ(got->kind, ModelKind::kFusion);

  // Large bodies cross the wire whole; over the limit is refused, saying so.
  auto large = remote->PutModel(Model("site-b", big));
  ASSERT_TRUE(large.ok()) << large.status().ToString();
  EXPECT_EQ(remote->GetModel("site-b", ModelKind::kFusion).value().body, big);
  auto over = remote->PutModel(Model("site-b", std::string(kMaxModelBodyBytes + 1, 'x')));
  EXPECT_EQ(over.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(over.status().message().find("1 MiB"), std::string::npos) << over.status().message();
  EXPECT_EQ(remote->PutModel(Model("", kBody)).status().code(), StatusCode::kInvalidArgument);
  StoredModel unknown = Model("site-a", kBody);
  unknown.kind = static_cast<ModelKind>(9);
  EXPECT_EQ(remote->PutModel(unknown).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(remote->GetModel("site-a", static_cast<ModelKind>(9)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(remote->GetModel("", ModelKind::kFusion).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(remote->GetModel("site-b", ModelKind::kFusion).value().version, 1) << "a refused put was stored";

  // Durable: the service restarted on the same file answers the same.
  ASSERT_EQ(server->process().Terminate(), 0) << server->process().Log();
  server.reset();
  auto again = MemoryServer::Start(o, &error);
  ASSERT_NE(again, nullptr) << error;
  auto remote2 = Connect(*again);
  auto back = remote2->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->id, "fusion-v2-6ca9fbd80414");
  EXPECT_EQ(back->body, kBody);
}

TEST(MemoryModelsService, CliShowsTheNewestModelOrSaysNoneIsStored) {
  TempDir dir;
  const std::string db = dir.File("ltm.db");
  {
    EmbeddedMemoryConfig cfg;
    cfg.db_path = db;
    auto memory = EmbeddedMemory::Open(cfg);
    ASSERT_TRUE(memory.ok()) << memory.status().ToString();
    ASSERT_TRUE((*memory)->PutModel(Model("default", R"({"old":true})")).ok());
    ASSERT_TRUE((*memory)->PutModel(Model("default", kBody, "fitted on 113 labelled events")).ok());
  }
  CliRun shown = RunCli(dir, {"memory", "--db", db, "model", "show"});
  EXPECT_EQ(shown.code, 0) << shown.log;
  EXPECT_NE(shown.out.find("fusion-v2-6ca9fbd80414"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("version:         2"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("fitted on 113 labelled events"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("created at:      20"), std::string::npos) << shown.out;
  // Pretty JSON in the body's own key order.
  EXPECT_NE(shown.out.find("{\n  \"weights\": [\n    0.5,\n    0.25\n  ],\n  \"bias\": -1\n}"),
            std::string::npos)
      << shown.out;
  EXPECT_EQ(shown.out.find("\"old\""), std::string::npos) << "an old version was shown";

  CliRun none = RunCli(dir, {"memory", "--db", db, "model", "show", "--ns", "site-z", "--kind", "fusion"});
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.log.find("no fusion model is stored for namespace 'site-z'"), std::string::npos) << none.log;
  EXPECT_TRUE(none.out.empty()) << none.out;

  CliRun bad_kind = RunCli(dir, {"memory", "--db", db, "model", "show", "--kind", "linear"});
  EXPECT_NE(bad_kind.code, 0);

  // The same through the service.
  MemoryServer::Options o;
  o.db = db;
  std::string error;
  auto server = MemoryServer::Start(o, &error);
  ASSERT_NE(server, nullptr) << error;
  CliRun remote =
      RunCli(dir, {"memory", "--target", server->address(), "model", "show", "--namespace", "default"});
  EXPECT_EQ(remote.code, 0) << remote.log;
  EXPECT_NE(remote.out.find("fusion-v2-6ca9fbd80414"), std::string::npos) << remote.out;
  CliRun remote_none =
      RunCli(dir, {"memory", "model", "show", "--ns", "site-z", "--target", server->address()});
  EXPECT_EQ(remote_none.code, 1);
  EXPECT_NE(remote_none.log.find("no fusion model is stored for namespace 'site-z'"), std::string::npos)
      << remote_none.log;
}

}  // namespace
}  // namespace locomem::memory::testing
