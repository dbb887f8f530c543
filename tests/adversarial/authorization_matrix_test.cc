// The authorization model of docs/SECURITY.md as a table: every role against
// every operation on its own and on foreign sessions, namespaces and events,
// over gRPC and REST, on the real binaries. A refused row must also leave
// memory as it was.
#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using grpc::StatusCode;

// What a call is aimed at, seen from site A's gateway token
// (sessions site-a-*, namespaces site-a and shared).
enum class Target { kOwn, kForeignSession, kForeignNamespace, kSharedNamespace, kNone };

const char* TargetName(Target t) {
  switch (t) {
    case Target::kOwn:
      return "own session, own namespace";
    case Target::kForeignSession:
      return "foreign session";
    case Target::kForeignNamespace:
      return "foreign namespace";
    case Target::kSharedNamespace:
      return "own session, shared namespace";
    case Target::kNone:
      return "-";
  }
  return "?";
}

struct Where {
  std::string session, ns, event;
};

// Events the ops token stored before the table runs, one per target.
Where Of(Target t) {
  switch (t) {
    case Target::kOwn:
      return {"site-a-1", "site-a", "ev-own"};
    case Target::kForeignSession:
      return {"site-b-1", "site-b", "ev-foreign-session"};
    case Target::kForeignNamespace:
      return {"site-a-1", "site-b", "ev-foreign-namespace"};
    case Target::kSharedNamespace:
      return {"site-a-1", "shared", "ev-shared"};
    case Target::kNone:
      return {};
  }
  return {};
}

StatusCode FromHttp(const httplib::Result& r) {
  if (!r) return StatusCode::UNKNOWN;
  if (r->status == 200) return StatusCode::OK;
  try {
    const std::string name = nlohmann::json::parse(r->body)["error"]["status"].get<std::string>();
    for (int c = 0; c <= 16; ++c) {
      const auto code = static_cast<StatusCode>(c);
      if (StatusCodeName(static_cast<locomem::StatusCode>(c)) == name) return code;
    }
  } catch (const std::exception&) {
  }
  return StatusCode::UNKNOWN;
}

using Operation = std::function<StatusCode(Deployment&, Caller, const Where&)>;

struct Row {
  std::string operation;
  Operation run;
  // Expected for anonymous / site A / ops, by target.
  std::map<Target, std::array<StatusCode, 3>> expected;
};

int g_ts = 0;  // spreads event times of one session

v1::PredictRequest EventAt(const Where& w) {
  return Deployment::Event(w.session, w.ns, "", 0.001 * ++g_ts);
}

std::string JsonFor(const Where& w) {
  return R"({"session_id":")" + w.session + R"(","namespace":")" + w.ns +
         R"(","command":"walk straight ahead","grid":")" + Base64(SmallGridJpeg()) + "\"}";
}

std::vector<Row> Table() {
  constexpr auto OK = StatusCode::OK, UA = StatusCode::UNAUTHENTICATED, PD = StatusCode::PERMISSION_DENIED,
                 NF = StatusCode::NOT_FOUND;
  const std::map<Target, std::array<StatusCode, 3>> predict = {{Target::kOwn, {UA, OK, OK}},
                                                               {Target::kForeignSession, {UA, PD, OK}},
                                                               {Target::kForeignNamespace, {UA, PD, OK}},
                                                               {Target::kSharedNamespace, {UA, OK, OK}}};
  const std::map<Target, std::array<StatusCode, 3>> feedback = {{Target::kOwn, {UA, OK, OK}},
                                                                {Target::kForeignSession, {UA, NF, OK}},
                                                                {Target::kForeignNamespace, {UA, NF, OK}},
                                                                {Target::kSharedNamespace, {UA, OK, OK}}};
  const std::map<Target, std::array<StatusCode, 3>> admin_only = {{Target::kOwn, {UA, PD, OK}},
                                                                  {Target::kForeignSession, {UA, PD, OK}}};
  return {
      {"gRPC Predict",
       [](Deployment& d, Caller c, const Where& w) { return d.Predict(c, EventAt(w)).error_code(); },
       predict},
      {"REST POST /v1/predict",
       [](Deployment& d, Caller c, const Where& w) {
         return FromHttp(d.Rest(c, "POST", "/v1/predict", JsonFor(w)));
       },
       predict},
      {"gRPC StreamPredict",
       [](Deployment& d, Caller c, const Where& w) {
         auto stub = v1::PredictionService::NewStub(d.prediction().Channel(d.tls()));
         auto ctx = CallContext(TokenOf(c));
         auto stream = stub->StreamPredict(ctx.get());
         stream->Write(EventAt(w));
         stream->WritesDone();
         v1::PredictResult r;
         StatusCode code = StatusCode::UNKNOWN;
         while (stream->Read(&r))
           code = r.has_error() ? static_cast<StatusCode>(r.error().code()) : StatusCode::OK;
         const grpc::Status s = stream->Finish();
         return s.ok() ? code : s.error_code();
       },
       predict},
      {"gRPC Predict with replay = true",
       [](Deployment& d, Caller c, const Where& w) {
         v1::PredictRequest e = EventAt(w);
         e.set_session_id(w.session + "-replay" + std::to_string(++g_ts));
         e.set_timestamp(3600);
         e.set_replay(true);
         return d.Predict(c, e).error_code();
       },
       admin_only},
      {"gRPC SubmitFeedback (event of the target)",
       [](Deployment& d, Caller c, const Where& w) {
         v1::FeedbackRequest f;
         f.set_event_id(w.event);
         f.set_confirmed_mode(v1::STAIR_ASCENSION);
         return d.Feedback(c, f).error_code();
       },
       feedback},
      {"REST POST /v1/feedback (event of the target)",
       [](Deployment& d, Caller c, const Where& w) {
         return FromHttp(d.Rest(c, "POST", "/v1/feedback",
                                R"({"event_id":")" + w.event + R"(","confirmed_mode":"Stair Ascension"})"));
       },
       feedback},
      {"REST GET /v1/sessions/{id}",
       [](Deployment& d, Caller c, const Where& w) {
         return FromHttp(d.Rest(c, "GET", "/v1/sessions/" + w.session));
       },
       admin_only},
      {"gRPC GetSession",
       [](Deployment& d, Caller c, const Where& w) {
         auto stub = v1::PredictionService::NewStub(d.prediction().Channel(d.tls()));
         auto ctx = CallContext(TokenOf(c));
         v1::GetSessionRequest req;
         req.set_session_id(w.session);
         v1::GetSessionResponse resp;
         return stub->GetSession(ctx.get(), req, &resp).error_code();
       },
       admin_only},
      {"REST GET /metrics",
       [](Deployment& d, Caller c, const Where&) { return FromHttp(d.Rest(c, "GET", "/metrics")); },
       {{Target::kNone, {UA, PD, OK}}}},
      {"memory gRPC GetLtmStats (gateway tokens are unknown there)",
       [](Deployment& d, Caller c, const Where&) {
         auto ctx = CallContext(TokenOf(c));
         v1::GetLtmStatsRequest req;
         v1::GetLtmStatsResponse resp;
         return d.MemoryStub()->GetLtmStats(ctx.get(), req, &resp).error_code();
       },
       {{Target::kNone, {UA, UA, OK}}}},
      {"REST GET /healthz",
       [](Deployment& d, Caller c, const Where&) { return FromHttp(d.Rest(c, "GET", "/healthz")); },
       {{Target::kNone, {OK, OK, OK}}}},
  };
}

TEST(AuthorizationMatrix, EveryRoleOperationAndTarget) {
  auto d = Deployment::Start();
  ASSERT_TRUE(d);
  for (Target t :
       {Target::kOwn, Target::kForeignSession, Target::kForeignNamespace, Target::kSharedNamespace}) {
    const Where w = Of(t);
    v1::PredictRequest e = Deployment::Event(w.session, w.ns, w.event, 0.0001 * static_cast<int>(t));
    const grpc::Status s = d->Predict(Caller::kOps, e);
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  const Caller callers[] = {Caller::kAnonymous, Caller::kSiteA, Caller::kOps};
  std::cout << "| operation | target | anonymous | gateway-site-a | ops |\n|---|---|---|---|---|\n";
  int rows = 0;
  for (const Row& row : Table()) {
    for (const auto& [target, expected] : row.expected) {
      std::string line = "| " + row.operation + " | " + TargetName(target);
      for (int i = 0; i < 3; ++i) {
        const auto stm_before = d->StmSessions();
        const auto ltm_before = d->LtmCounts();
        const auto labels_before = d->LtmEvent(Of(target).event.empty() ? "ev-own" : Of(target).event);
        const StatusCode got = row.run(*d, callers[i], Of(target));
        EXPECT_EQ(got, expected[static_cast<std::size_t>(i)])
            << row.operation << " / " << TargetName(target) << " / " << CallerName(callers[i]);
        if (got != StatusCode::OK) {
          EXPECT_EQ(d->StmSessions().size(), stm_before.size()) << row.operation << " refused but wrote STM";
          EXPECT_EQ(d->LtmCounts(), ltm_before) << row.operation << " refused but wrote LTM";
          const auto labels_after = d->LtmEvent(Of(target).event.empty() ? "ev-own" : Of(target).event);
          if (labels_before && labels_after) {
            EXPECT_EQ(labels_after->confirmed_mode(), labels_before->confirmed_mode())
                << row.operation << " refused but labelled";
          }
        }
        line +=
            " | " +
            std::string(got == StatusCode::OK ? "OK" : StatusCodeName(static_cast<locomem::StatusCode>(got)));
        ++rows;
      }
      std::cout << line << " |\n";
    }
  }
  RecordProperty("cells", rows);
}

}  // namespace
}  // namespace locomem::testing
