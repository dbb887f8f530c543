// Every MemoryService RPC of the REAL locomem-memory binary (tokens from a
// token file, TLS and plaintext): no token and a wrong token are
// UNAUTHENTICATED, a gateway token is PERMISSION_DENIED (LTM/STM
// administration is admin-only), the admin token passes; refused writes
// change nothing (sessions, LTM stats, labels, fitted models). Fitted models
// through RemoteMemory: a non-admin token cannot store one, a namespace-scoped
// token reaches only its namespaces, and PutModel stays admin-only when the
// MemoryService rule is relaxed.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cert_fixture.h"
#include "locomem/service/remote_memory.h"
#include "service_launch.h"
#include "test_servers.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;
using Stub = v1::MemoryService::Stub;

v1::LtmEvent Event(const std::string& id) {
  v1::LtmEvent e;
  e.set_id(id);
  e.set_namespace_("default");
  for (int i = 0; i < 8; ++i) {
    e.add_text_embedding(i == 0 ? 1.0f : 0.0f);
    e.add_image_embedding(i == 1 ? 1.0f : 0.0f);
  }
  e.set_mode(v1::LEVEL_GROUND_NAVIGATION);
  e.set_command("walk ahead");
  e.set_summary("corridor");
  e.set_timestamp(100.0);
  e.set_importance(0.5);
  e.set_session_id("w1");
  e.mutable_scores()->set_confidence(0.8);
  return e;
}

struct Rpc {
  const char* name;
  std::function<grpc::Status(Stub&, grpc::ClientContext*)> call;
};

/// Ids the server assigned to the events added by admitted calls.
struct Ids {
  std::string single = "e-single", batch_second = "e-batch-2";
};

/// One call of each of the 14 RPCs, with requests that would change the store when admitted.
std::vector<Rpc> AllRpcs(Ids& ids) {
  return {
      {"AppendStm",
       [](Stub& s, grpc::ClientContext* c) {
         v1::AppendStmRequest r;
         r.set_session_id("w1");
         r.mutable_entry()->set_timestamp(100.0);
         r.mutable_entry()->set_command("walk ahead");
         r.mutable_entry()->set_mode(v1::LEVEL_GROUND_NAVIGATION);
         v1::AppendStmResponse o;
         return s.AppendStm(c, r, &o);
       }},
      {"GetStmContext",
       [](Stub& s, grpc::ClientContext* c) {
         v1::GetStmContextRequest r;
         r.set_session_id("w1");
         v1::GetStmContextResponse o;
         return s.GetStmContext(c, r, &o);
       }},
      {"ClearSession",
       [](Stub& s, grpc::ClientContext* c) {
         v1::ClearSessionRequest r;
         r.set_session_id("w1");
         v1::ClearSessionResponse o;
         return s.ClearSession(c, r, &o);
       }},
      {"ListSessions",
       [](Stub& s, grpc::ClientContext* c) {
         v1::ListSessionsRequest r;
         v1::ListSessionsResponse o;
         return s.ListSessions(c, r, &o);
       }},
      {"AddLtmEvent",
       [&ids](Stub& s, grpc::ClientContext* c) {
         v1::AddLtmEventRequest r;
         *r.mutable_event() = Event("e-single");
         v1::AddLtmEventResponse o;
         grpc::Status st = s.AddLtmEvent(c, r, &o);
         if (st.ok()) ids.single = o.id();
         return st;
       }},
      {"AddLtmEvents",
       [&ids](Stub& s, grpc::ClientContext* c) {
         v1::AddLtmEventsRequest r;
         *r.add_events() = Event("e-batch-1");
         *r.add_events() = Event("e-batch-2");
         v1::AddLtmEventsResponse o;
         grpc::Status st = s.AddLtmEvents(c, r, &o);
         if (st.ok() && o.ids_size() == 2) ids.batch_second = o.ids(1);
         return st;
       }},
      {"QueryLtm",
       [](Stub& s, grpc::ClientContext* c) {
         v1::QueryLtmRequest r;
         r.set_namespace_("default");
         for (int i = 0; i < 8; ++i) {
           r.add_text_embedding(i == 0 ? 1.0f : 0.0f);
           r.add_image_embedding(i == 1 ? 1.0f : 0.0f);
         }
         v1::QueryLtmResponse o;
         return s.QueryLtm(c, r, &o);
       }},
      {"GetLtmStats",
       [](Stub& s, grpc::ClientContext* c) {
         v1::GetLtmStatsRequest r;
         v1::GetLtmStatsResponse o;
         return s.GetLtmStats(c, r, &o);
       }},
      {"LabelLtmEvent",
       [&ids](Stub& s, grpc::ClientContext* c) {
         v1::LabelLtmEventRequest r;
         r.set_id(ids.single);
         r.set_confirmed_mode(v1::STAIR_ASCENSION);
         v1::LabelLtmEventResponse o;
         return s.LabelLtmEvent(c, r, &o);
       }},
      {"GetLtmEvent",
       [&ids](Stub& s, grpc::ClientContext* c) {
         v1::GetLtmEventRequest r;
         r.set_id(ids.single);
         v1::GetLtmEventResponse o;
         return s.GetLtmEvent(c, r, &o);
       }},
      {"DeleteLtmEvent",
       [&ids](Stub& s, grpc::ClientContext* c) {
         v1::DeleteLtmEventRequest r;
         r.set_id(ids.batch_second);
         v1::DeleteLtmEventResponse o;
         return s.DeleteLtmEvent(c, r, &o);
       }},
      {"PutModel",
       [](Stub& s, grpc::ClientContext* c) {
         v1::PutModelRequest r;
         r.mutable_model()->set_namespace_("default");
         r.mutable_model()->set_kind(v1::MODEL_KIND_FUSION);
         r.mutable_model()->set_body(R"({"weights":[1]})");
         v1::PutModelResponse o;
         return s.PutModel(c, r, &o);
       }},
      {"GetModel",
       [](Stub& s, grpc::ClientContext* c) {
         v1::GetModelRequest r;
         r.set_namespace_("default");
         r.set_kind(v1::MODEL_KIND_FUSION);
         v1::GetModelResponse o;
         return s.GetModel(c, r, &o);
       }},
      {"RunMaintenance",
       [](Stub& s, grpc::ClientContext* c) {
         v1::RunMaintenanceRequest r;
         r.set_as_of(100.0);  // the events' own time: nothing decays or is pruned
         v1::RunMaintenanceResponse o;
         return s.RunMaintenance(c, r, &o);
       }},
  };
}

struct Snapshot {
  int sessions = 0;
  long long events = 0, labelled = 0;
  long long model_version = 0;  // of namespace "default"; 0 = none
  bool operator==(const Snapshot&) const = default;
};

Snapshot Take(Stub& stub) {
  Snapshot s;
  auto c1 = CallContext(kAdminToken);
  v1::ListSessionsRequest lr;
  v1::ListSessionsResponse lo;
  EXPECT_TRUE(stub.ListSessions(c1.get(), lr, &lo).ok());
  s.sessions = lo.sessions_size();
  auto c2 = CallContext(kAdminToken);
  v1::GetLtmStatsRequest sr;
  v1::GetLtmStatsResponse so;
  EXPECT_TRUE(stub.GetLtmStats(c2.get(), sr, &so).ok());
  for (const auto& ns : so.namespaces()) {
    s.events += ns.events();
    s.labelled += ns.labelled();
  }
  auto c3 = CallContext(kAdminToken);
  v1::GetModelRequest mr;
  mr.set_namespace_("default");
  mr.set_kind(v1::MODEL_KIND_FUSION);
  v1::GetModelResponse mo;
  const grpc::Status ms = stub.GetModel(c3.get(), mr, &mo);
  EXPECT_TRUE(ms.ok() || ms.error_code() == StatusCode::NOT_FOUND) << ms.error_message();
  s.model_version = ms.ok() ? mo.model().version() : 0;
  return s;
}

class MemoryRpcAuth : public ::testing::TestWithParam<bool> {};

TEST_P(MemoryRpcAuth, EveryRpcIsAdminOnlyAndRefusedCallsChangeNothing) {
  ASSERT_TRUE(Certs().error.empty()) << Certs().error;
  const bool tls = GetParam();
  const std::string dir = MakeTempDir("locomem-memrpc");
  Launch l;
  l.config_yaml = "security:\n  tokens_file: " + WriteTokenFile(dir) + "\n" + (tls ? ServerTlsYaml() : "");
  l.probe_tls = tls ? TestClientTls() : security::TlsClientConfig{};
  auto memory = StartMemoryService(l);
  ASSERT_TRUE(memory);
  auto stub = v1::MemoryService::NewStub(memory->Channel(l.probe_tls));
  const Snapshot empty = Take(*stub);
  Ids ids;
  const std::vector<Rpc> rpcs = AllRpcs(ids);

  for (const auto& rpc : rpcs) {
    SCOPED_TRACE(rpc.name);
    EXPECT_EQ(rpc.call(*stub, CallContext("").get()).error_code(), StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(rpc.call(*stub, CallContext("wrong-token-0123456789abcdef").get()).error_code(),
              StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(rpc.call(*stub, CallContext(kGatewayToken).get()).error_code(), StatusCode::PERMISSION_DENIED);
  }
  EXPECT_TRUE(Take(*stub) == empty) << "a refused call changed the store";

  Snapshot after;
  for (const auto& rpc : rpcs) {
    SCOPED_TRACE(rpc.name);
    // (before maintenance, which may decay and prune what the calls added)
    if (std::string(rpc.name) == "RunMaintenance") after = Take(*stub);
    const grpc::Status s = rpc.call(*stub, CallContext(kAdminToken).get());
    EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  }
  EXPECT_EQ(after.sessions, 0) << "ClearSession ran after AppendStm";
  EXPECT_EQ(after.events, 2) << "three added, one deleted";
  EXPECT_EQ(after.labelled, 1);
  EXPECT_EQ(after.model_version, 1) << "the admin's PutModel was stored once";
  EXPECT_EQ(memory->process->Terminate(), 0) << memory->Log();
}

INSTANTIATE_TEST_SUITE_P(Transport, MemoryRpcAuth, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Tls" : "Plaintext"; });

constexpr char kSiteAAdminToken[] = "sitea-admin-token-0123456789abcdef";

StoredModel FusionModel(const std::string& ns) {
  StoredModel m;
  m.ns = ns;
  m.body = R"({"weights":[0.5]})";
  m.description = "test";
  return m;
}

std::unique_ptr<service::RemoteMemory> RemoteAs(const Service& memory, const std::string& token) {
  service::RemoteMemoryOptions o;
  o.target = memory.grpc_address();
  o.default_timeout = std::chrono::seconds(30);
  o.bearer_token = token;
  return std::make_unique<service::RemoteMemory>(o);
}

TEST(MemoryModelAuth, OnlyAdminsStoreModelsAndScopedTokensStayInTheirNamespaces) {
  const std::string dir = MakeTempDir("locomem-modelauth");
  Launch l;
  l.config_yaml = "security:\n  tokens_file: " +
                  WriteTokenFile(dir, std::string("  - {name: ops-a, role: admin, token: ") +
                                          kSiteAAdminToken + ", namespaces: [\"site-a\"]}\n") +
                  "\n";
  auto memory = StartMemoryService(l);
  ASSERT_TRUE(memory);
  auto admin = RemoteAs(*memory, kAdminToken);
  auto gateway = RemoteAs(*memory, kGatewayToken);
  auto site_a = RemoteAs(*memory, kSiteAAdminToken);

  auto refused = gateway->PutModel(FusionModel("site-a"));
  EXPECT_EQ(refused.status().code(), locomem::StatusCode::kPermissionDenied) << refused.status().ToString();
  EXPECT_EQ(gateway->GetModel("site-a", ModelKind::kFusion).status().code(),
            locomem::StatusCode::kPermissionDenied);
  EXPECT_EQ(RemoteAs(*memory, "")->PutModel(FusionModel("site-a")).status().code(),
            locomem::StatusCode::kUnauthenticated);
  EXPECT_EQ(admin->GetModel("site-a", ModelKind::kFusion).status().code(), locomem::StatusCode::kNotFound)
      << "a refused PutModel stored a model";

  auto stored = admin->PutModel(FusionModel("site-a"));
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(stored->version, 1);
  auto read = site_a->GetModel("site-a", ModelKind::kFusion);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->id, stored->id);
  EXPECT_EQ(site_a->PutModel(FusionModel("site-a")).value().version, 2);

  // Outside its namespaces the scoped admin is refused, naming the namespace.
  auto foreign = site_a->PutModel(FusionModel("site-b"));
  EXPECT_EQ(foreign.status().code(), locomem::StatusCode::kPermissionDenied);
  EXPECT_NE(foreign.status().message().find("site-b"), std::string::npos) << foreign.status().message();
  EXPECT_EQ(site_a->GetModel("site-b", ModelKind::kFusion).status().code(),
            locomem::StatusCode::kPermissionDenied);
  EXPECT_EQ(admin->GetModel("site-b", ModelKind::kFusion).status().code(), locomem::StatusCode::kNotFound);
  EXPECT_EQ(memory->process->Terminate(), 0) << memory->Log();
}

TEST(MemoryModelAuth, PutModelStaysAdminOnlyWhenMemoryRulesAreRelaxed) {
  const std::string dir = MakeTempDir("locomem-modelrule");
  Launch l;
  l.config_yaml = "security:\n  tokens_file: " + WriteTokenFile(dir) +
                  "\n  grpc_access: {\"/locomem.v1.MemoryService/*\": gateway}\n";
  auto memory = StartMemoryService(l);
  ASSERT_TRUE(memory);
  auto admin = RemoteAs(*memory, kAdminToken);
  auto gateway = RemoteAs(*memory, kGatewayToken);
  ASSERT_TRUE(admin->PutModel(FusionModel("default")).ok());
  // Reading follows the relaxed MemoryService rule (as QueryLtm does) ...
  auto read = gateway->GetModel("default", ModelKind::kFusion);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->version, 1);
  // ... storing keeps its own admin rule.
  EXPECT_EQ(gateway->PutModel(FusionModel("default")).status().code(),
            locomem::StatusCode::kPermissionDenied);
  EXPECT_EQ(admin->GetModel("default", ModelKind::kFusion).value().version, 1);
  EXPECT_EQ(memory->process->Terminate(), 0) << memory->Log();
}

}  // namespace
}  // namespace locomem::testing
