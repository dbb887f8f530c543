// Pressure from one tenant must not reach another: a site's flood of events
// gets turns, not the queue; spoken commands are recognised beside the
// workers, not on them; a token holder's half-open calls are capped and
// timed out; events that cannot start in time are answered by the fast path
// (when configured) or shed with REST 503 + Retry-After.
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "hostile_fixture.h"
#include "locomem/synth/speech.h"
#include "raw_h2.h"
#include "support/installed.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;

constexpr char kPredict[] = "/locomem.v1.PredictionService/Predict";

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// `events` events of `caller` over `sessions` sessions on one StreamPredict; every result read.
std::vector<v1::PredictResult> Stream(Deployment& d, Caller caller, const std::string& ns,
                                      const std::string& prefix, int events, int sessions,
                                      const std::string& audio = "") {
  std::vector<v1::PredictRequest> requests;
  for (int i = 0; i < events; ++i) {
    v1::PredictRequest r = SmallEvent(prefix + std::to_string(i % sessions), ns, i * 1e-3);
    if (!audio.empty()) {
      r.clear_command();
      r.set_audio(audio);
    }
    requests.push_back(std::move(r));
  }
  return StreamEvents(d, caller, requests);
}

TEST(Pressure, OneSitesFloodGetsTurnsNotTheWholeQueue) {
  DeploymentOptions o;
  // Everything queues (no budget, no caps in reach): only the order of turns differs.
  o.server_yaml =
      "decision_budget_ms: 0\noverload_action: queue\nworkers: 1\nmax_outstanding_per_principal: 5000\n"
      "stream_max_outstanding_events: 5000";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  std::vector<v1::PredictResult> flood;
  std::thread a([&] { flood = Stream(*d, Caller::kSiteA, "site-a", "site-a-flood-", 400, 100); });
  std::this_thread::sleep_for(300ms);  // the flood is queued
  std::vector<double> b_queue;
  for (int i = 0; i < 10; ++i) {
    v1::PredictResult r;
    ASSERT_TRUE(
        d->Predict(Caller::kSiteB, SmallEvent("site-b-calm-" + std::to_string(i), "site-b"), &r).ok());
    b_queue.push_back(StageMs(r, "queue"));
  }
  a.join();
  ASSERT_EQ(flood.size(), 400u);
  std::vector<double> a_queue;
  for (const auto& r : flood) {
    ASSERT_FALSE(r.has_error()) << r.error().message();
    a_queue.push_back(StageMs(r, "queue"));
  }
  RecordProperty("site_a_median_queue_ms", static_cast<int>(Median(a_queue)));
  RecordProperty("site_b_median_queue_ms", static_cast<int>(Median(b_queue)));
  // In turn, site B waits for about one of site A's events, not for its backlog.
  EXPECT_LT(Median(b_queue) * 5, Median(a_queue))
      << "site B's events waited behind site A's flood (median " << Median(b_queue) << " ms vs "
      << Median(a_queue) << " ms)";
}

TEST(Pressure, SpokenCommandsAreRecognisedBesideTheWorkersNotOnThem) {
  LOCOMEM_REQUIRE_INSTALLED(synth::SpeechToolsAvailable(),
                            "flite or sox is not installed: no speech to send");
  synth::SpeechOptions voice;
  voice.noise = "site";
  auto clip = synth::RenderSpeech(
      "I am climbing down this ladder now, then I walk over to the scaffold and up the stairs, "
      "carefully, one step at a time, and then I stop and wait for the crane",
      voice);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  DeploymentOptions o;
  o.server_yaml =
      "decision_budget_ms: 0\noverload_action: queue\nworkers: 2\nspeech_max_queued: 200\nspeech_budget_ms: "
      "0";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  std::vector<std::vector<v1::PredictResult>> spoken(6);
  std::vector<std::thread> talkers;
  for (int c = 0; c < 6; ++c) {
    talkers.emplace_back([&, c] {
      spoken[static_cast<std::size_t>(c)] =
          Stream(*d, Caller::kSiteA, "site-a", "site-a-talk-" + std::to_string(c) + "-", 3, 1, *clip);
    });
  }
  std::this_thread::sleep_for(500ms);
  std::vector<double> text_queue, text_total;
  std::atomic<bool> talking{true};
  std::thread waiter([&] {
    for (auto& t : talkers) t.join();
    talking = false;
  });
  for (int i = 0; talking.load() && i < 2000; ++i) {
    v1::PredictResult r;
    const v1::PredictRequest text = SmallEvent("site-b-text-" + std::to_string(i), "site-b");
    const auto sent = std::chrono::steady_clock::now();
    ASSERT_TRUE(d->Predict(Caller::kSiteB, text, &r).ok());
    text_total.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent).count());
    text_queue.push_back(StageMs(r, "queue"));
  }
  waiter.join();
  // Every spoken event was recognised (or found nothing to hear), none was lost.
  std::vector<double> asr;
  for (const auto& results : spoken) {
    EXPECT_EQ(results.size(), 3u);
    for (const auto& r : results) {
      if (!r.has_error()) {
        asr.push_back(StageMs(r, "asr"));
      } else {
        EXPECT_NE(r.error().code(), static_cast<int>(StatusCode::kInternal)) << r.error().message();
      }
    }
  }
  const double asr_seconds =
      d->Metric("locomem_asr_duration_seconds_sum{recognizer=\"pocketsphinx\"}").value_or(0);
  const double asr_count =
      d->Metric("locomem_asr_duration_seconds_count{recognizer=\"pocketsphinx\"}").value_or(0);
  ASSERT_GT(asr_count, 0);
  ASSERT_FALSE(text_queue.empty());
  const double asr_ms = 1000 * asr_seconds / asr_count;
  std::sort(text_queue.begin(), text_queue.end());
  const double text_max = text_queue.back();
  // The 95th percentile, not the maximum: on a shared two-core machine one
  // text event can lose its core to the recognisers for a scheduling slice.
  // A text event that waited for recognitions would put most of them there.
  const double text_p95 = text_queue[text_queue.size() * 95 / 100];
  RecordProperty("asr_mean_ms", static_cast<int>(asr_ms));
  RecordProperty("text_max_queue_ms", static_cast<int>(text_max));
  RecordProperty("text_p95_queue_ms", static_cast<int>(text_p95));
  std::sort(text_total.begin(), text_total.end());
  RecordProperty("text_events", static_cast<int>(text_total.size()));
  RecordProperty("text_p50_ms", static_cast<int>(text_total[text_total.size() / 2]));
  RecordProperty("text_p99_ms", static_cast<int>(text_total[text_total.size() * 99 / 100]));
  // Text events did not wait for recognitions to finish.
  EXPECT_LT(text_p95 * 4, asr_ms) << "text waited " << text_p95 << " ms (95th percentile; at most "
                                  << text_max << " ms); one recognition takes " << asr_ms << " ms";
}

TEST(Pressure, ATokenHoldersHalfOpenCallsAreCappedAndTimedOut) {
  DeploymentOptions o;
  o.server_yaml =
      "grpc_max_threads: 128\ngrpc_max_calls_per_principal: 20\ngrpc_first_message_timeout_ms: 1500";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const int pid = d->prediction().process->pid();
  const long before = ProcStatusKb(pid, "Threads");
  auto conn = RawH2Connection::Open(d->prediction().grpc_port, 65535);
  ASSERT_TRUE(conn);
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 60; ++i) ids.push_back(conn->StartCall(kPredict, kSiteAToken));
  conn->Pump(300ms);
  // Past its share the token holder is refused at once; the calls it holds
  // wait for their message on gRPC's callback API, holding no thread.
  int refused_at_once = 0;
  for (std::uint32_t id : ids)
    if (conn->stream(id).ended || conn->stream(id).reset) ++refused_at_once;
  EXPECT_GE(refused_at_once, 40);
  EXPECT_LE(ProcStatusKb(pid, "Threads"), before + 8);
  // Another principal still gets threads and answers meanwhile.
  EXPECT_TRUE(d->Predict(Caller::kSiteB, SmallEvent("site-b-meanwhile", "site-b")).ok());
  // The held calls end at their first-message timeout.
  int ended = 0;
  for (std::uint32_t id : ids)
    if (conn->WaitClosed(id, 5s)) ++ended;
  EXPECT_EQ(ended, 60);
  // The timer resets a call before its handler counts it: wait for the count.
  double timed_out = 0;
  for (int i = 0; i < 100 && timed_out < 20; ++i) {
    timed_out = d->Metric("locomem_errors_total{code=\"DEADLINE_EXCEEDED\",transport=\"grpc\"}").value_or(0);
    if (timed_out < 20) std::this_thread::sleep_for(50ms);
  }
  RecordProperty("refused_at_once", refused_at_once);
  EXPECT_EQ(timed_out, 20);
  EXPECT_GE(d->Metric("locomem_errors_total{code=\"RESOURCE_EXHAUSTED\",transport=\"grpc\"}").value_or(0),
            40);
  // The token holder's own calls are answered again.
  EXPECT_TRUE(d->Predict(Caller::kSiteA, SmallEvent("site-a-after", "site-a")).ok());
}

TEST(Pressure, TheFastPathAnswersWhatCannotStartInTimeWithoutMemory) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 100\noverload_action: fast_path\nworkers: 2";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  const auto results = Stream(*d, Caller::kSiteA, "site-a", "site-a-fast-", 300, 300);
  ASSERT_EQ(results.size(), 300u);
  int full = 0, fast = 0, shed = 0;
  std::vector<std::string> fast_ids;
  for (const auto& r : results) {
    if (r.has_error()) {
      EXPECT_EQ(r.error().code(), static_cast<int>(StatusCode::kResourceExhausted)) << r.error().message();
      if (shed == 0) RecordProperty("first_shed", r.error().message());
      ++shed;
    } else if (r.degraded()) {
      EXPECT_NE(r.fallback_reason().find("fast_path"), std::string::npos) << r.fallback_reason();
      EXPECT_EQ(r.condition(), v1::NO_MEM);
      ++fast;
      fast_ids.push_back(r.event_id());
    } else {
      ++full;
    }
  }
  RecordProperty("full", full);
  RecordProperty("fast", fast);
  RecordProperty("shed", shed);
  EXPECT_GT(fast, 0) << "nothing was answered by the fast path (" << full << " full, " << shed << " shed)";
  EXPECT_EQ(d->Metric("locomem_events_fast_path_total").value_or(0), fast);
  // A fast-path answer is not remembered: neither in LTM nor in its session's STM.
  const auto stm = d->StmSessions();
  for (const std::string& id : fast_ids) {
    EXPECT_FALSE(d->LtmEvent(id).has_value()) << id;
  }
  for (const auto& r : results) {
    if (!r.has_error() && r.degraded()) {
      EXPECT_EQ(stm.count(r.session_id()), 0u) << r.session_id();
    }
  }
}

TEST(Pressure, AShedRestEventIs503WithRetryAfter) {
  DeploymentOptions o;
  o.server_yaml = "decision_budget_ms: 30\nworkers: 1";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  // 24 clients of one site post at once, over and over.
  std::mutex mu;
  std::map<int, int> statuses;
  bool retry_after = true;
  std::string shed_body;
  std::vector<std::thread> clients;
  for (int c = 0; c < 24; ++c) {
    clients.emplace_back([&, c] {
      for (int i = 0; i < 15; ++i) {
        const v1::PredictRequest event =
            SmallEvent("site-b-rest-" + std::to_string(c) + "-" + std::to_string(i), "site-b");
        std::string body;
        if (!google::protobuf::util::MessageToJsonString(event, &body).ok()) return;
        auto r = d->Rest(Caller::kSiteB, "POST", "/v1/predict", body);
        std::lock_guard lock(mu);
        ++statuses[r ? r->status : -1];
        if (r && r->status == 503) {
          retry_after = retry_after && r->has_header("Retry-After");
          shed_body = r->body;
        }
      }
    });
  }
  for (auto& t : clients) t.join();
  for (const auto& [status, n] : statuses)
    EXPECT_TRUE(status == 200 || status == 503) << n << " answers with " << status;
  ASSERT_GT(statuses[503], 0) << "no REST event was shed (" << statuses[200] << " answered)";
  EXPECT_TRUE(retry_after);
  EXPECT_NE(shed_body.find("\"reason\":\"OVERLOADED\""), std::string::npos) << shed_body;
  EXPECT_NE(shed_body.find("decision budget"), std::string::npos) << shed_body;
}

}  // namespace
}  // namespace locomem::testing
