// Every MemoryService RPC of the REAL locomem-memory binary (tokens from a
// token file, TLS and plaintext): no token and a wrong token are
// UNAUTHENTICATED, a gateway token is PERMISSION_DENIED (LTM/STM
// administration is admin-only), the admin token passes; refused writes
// change nothing (sessions, LTM stats, labels).
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cert_fixture.h"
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

/// One call of each of the 12 RPCs, with requests that would change the store when admitted.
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
  EXPECT_EQ(memory->process->Terminate(), 0) << memory->Log();
}

INSTANTIATE_TEST_SUITE_P(Transport, MemoryRpcAuth, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "Tls" : "Plaintext"; });

}  // namespace
}  // namespace locomem::testing
