// The REST listener against greedy and slow clients: an oversized chunked
// body, 70 connections trickling header lines, 70 trickling a declared body.
// Checks the refusals, /healthz latency during the attack, the server's RSS.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "hostile_fixture.h"

namespace locomem::testing {
namespace {

using Clock = std::chrono::steady_clock;

/// /healthz latencies measured every 200 ms for `duration`.
std::vector<double> ProbeHealth(Deployment& d, std::chrono::milliseconds duration) {
  std::vector<double> out;
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    out.push_back(d.HealthzMs());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return out;
}

void ExpectHealthy(const std::vector<double>& latencies, const std::string& during) {
  ASSERT_FALSE(latencies.empty());
  double worst = 0;
  for (double ms : latencies) {
    EXPECT_GE(ms, 0) << "/healthz failed during " << during;
    worst = std::max(worst, ms);
  }
  EXPECT_LT(worst, 1000) << "/healthz took " << worst << " ms during " << during;
  ::testing::Test::RecordProperty("healthz_worst_ms", static_cast<int>(worst));
}

TEST(HttpTransport, AChunkedBodyOverTheLimitIsRefusedEarlyAndCheaply) {
  DeploymentOptions o;
  o.server_yaml = "http_max_body_bytes: 262144";
  auto d = Deployment::Start(o);
  ASSERT_TRUE(d);
  // Warm up the allocator and the handler with one valid request.
  ASSERT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-w", "site-a")).ok());
  const long rss_before = d->PredictionRssKb();
  const long hwm_before = d->PredictionHwmKb();

  const int fd = ConnectLoopback(d->prediction().http_port);
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(SendAll(
      fd, std::string("POST /v1/predict HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer ") +
              kSiteAToken + "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"));
  const std::string chunk = "10000\r\n" + std::string(0x10000, ' ') + "\r\n";
  const std::size_t total = 200u << 20;
  std::size_t sent = 0;
  std::string response;
  while (sent < total) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0) break;  // the server answered before the end
    if (!SendAll(fd, chunk)) break;
    sent += 0x10000;
  }
  response = ReadFor(fd, std::chrono::seconds(10));
  ::close(fd);
  EXPECT_EQ(HttpStatusOf(response), 413) << response.substr(0, 300);
  EXPECT_NE(response.find("configured limit of 262144 bytes"), std::string::npos) << response.substr(0, 400);
  EXPECT_LT(sent, 32u << 20) << "the server read " << (sent >> 20) << " MiB before refusing";

  const long rss_growth = d->PredictionRssKb() - rss_before;
  const long hwm_growth = d->PredictionHwmKb() - hwm_before;
  RecordProperty("rss_growth_kb", static_cast<int>(rss_growth));
  RecordProperty("hwm_growth_kb", static_cast<int>(hwm_growth));
  EXPECT_LT(hwm_growth, 2 * 1024) << "peak RSS grew by " << hwm_growth << " KiB";
  EXPECT_LT(rss_growth, 2 * 1024) << "RSS grew by " << rss_growth << " KiB";
  // The listener still serves.
  EXPECT_TRUE(d->Predict(Caller::kSiteA, Deployment::Event("site-a-w", "site-a", "", 1)).ok());
}

class SlowClients : public ::testing::Test {
 protected:
  void SetUp() override {
    DeploymentOptions o;
    // A short header timeout so that the test sees the slow clients shed.
    o.server_yaml = "http_header_timeout_ms: 4000\nhttp_min_body_bytes_per_second: 1024";
    d_ = Deployment::Start(o);
    ASSERT_TRUE(d_);
  }
  /// Opens `n` connections, round robin from `sources`, sends `start` on
  /// each, then `drip` every 2 s on all of them for `duration` (while probing
  /// /healthz from 127.0.0.1), and returns what each connection received.
  std::vector<std::string> Attack(int n, const std::vector<std::string>& sources, const std::string& start,
                                  const std::string& drip, std::chrono::seconds duration,
                                  std::vector<double>* health) {
    std::vector<int> fds;
    for (int i = 0; i < n; ++i) {
      const int fd =
          ConnectLoopback(d_->prediction().http_port, sources[static_cast<std::size_t>(i) % sources.size()]);
      EXPECT_GE(fd, 0);
      if (fd >= 0 && SendAll(fd, start)) fds.push_back(fd);
    }
    std::atomic<bool> stop{false};
    std::thread dripper([&] {
      while (!stop) {
        for (int fd : fds) SendAll(fd, drip);
        for (int i = 0; i < 20 && !stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
    *health = ProbeHealth(*d_, duration);
    stop = true;
    dripper.join();
    std::vector<std::string> got;
    for (int fd : fds) {
      got.push_back(ReadFor(fd, std::chrono::milliseconds(200)));
      ::close(fd);
    }
    return got;
  }
  std::unique_ptr<Deployment> d_;
};

TEST_F(SlowClients, SeventyHeaderTricklersDoNotStopHealthChecks) {
  std::vector<double> health;
  // From the probe's own address: over the per-address cap, only probes are served.
  const auto got = Attack(70, {"127.0.0.1"}, "GET /v1/sessions/site-a-1 HTTP/1.1\r\nHost: x\r\n",
                          "X-Slow: 1\r\n", std::chrono::seconds(6), &health);
  ExpectHealthy(health, "70 header tricklers");
  int timed_out = 0, refused = 0;
  for (const auto& r : got) {
    const int status = HttpStatusOf(r);
    if (status == 408) {
      ++timed_out;
      EXPECT_NE(r.find("server.http_header_timeout_ms"), std::string::npos) << r;
    } else if (status == 503) {
      ++refused;
      EXPECT_NE(r.find("Retry-After: 1"), std::string::npos) << r;
      EXPECT_NE(r.find("server.http_max_connections_per_client"), std::string::npos) << r;
    } else {
      ADD_FAILURE() << "a slow client was not shed: '" << r.substr(0, 200) << "'";
    }
  }
  // The per-address cap is 32 (a probe counted at the same moment may take one slot).
  EXPECT_EQ(refused + timed_out, 70);
  EXPECT_GE(refused, 70 - 32);
  EXPECT_GE(timed_out, 30);
  // Shed connections are counted.
  EXPECT_GE(d_->Metric("locomem_http_shed_connections_total{reason=\"header_timeout\"}").value_or(0), 30);
  EXPECT_GE(d_->Metric("locomem_http_shed_connections_total{reason=\"too_many_connections\"}").value_or(0),
            38);
}

TEST_F(SlowClients, SeventyBodyTricklersDoNotStopHealthChecks) {
  std::vector<double> health;
  const std::string start = std::string("POST /v1/predict HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer ") +
                            kSiteAToken +
                            "\r\nContent-Type: application/json\r\nContent-Length: 1000000\r\n\r\n{";
  // From three other addresses than the probe's, each under the cap of 32:
  // every connection is held until it is found too slow.
  const auto got =
      Attack(70, {"127.0.0.2", "127.0.0.3", "127.0.0.4"}, start, " ", std::chrono::seconds(6), &health);
  ExpectHealthy(health, "70 body tricklers");
  ASSERT_EQ(got.size(), 70u);
  for (const auto& r : got) {
    EXPECT_EQ(HttpStatusOf(r), 408) << r.substr(0, 200);
    EXPECT_NE(r.find("slower than 1024 bytes/s"), std::string::npos) << r.substr(0, 300);
  }
  EXPECT_TRUE(d_->StmSessions().empty()) << "a trickled body was predicted";
}

}  // namespace
}  // namespace locomem::testing
