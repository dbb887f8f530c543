// The shared circuit breaker (locomem/agent/circuit_breaker.h) on a manual
// clock: closed -> open after N consecutive failures -> half-open after the
// cool-down with exactly one probe -> closed on success / open on failure.
#include "locomem/agent/circuit_breaker.h"

#include <gtest/gtest.h>

#include <vector>

namespace locomem::agent {
namespace {

using namespace std::chrono_literals;
using Clock = CircuitBreaker::Clock;

class CircuitBreakerTest : public ::testing::Test {
 protected:
  CircuitBreaker Make(int failures, std::chrono::milliseconds open_for) {
    return CircuitBreaker(failures, open_for, [this] { return now_; });
  }
  Clock::time_point now_ = Clock::now();
};

TEST_F(CircuitBreakerTest, OpensAfterConsecutiveFailuresOnly) {
  auto b = Make(3, 1000ms);
  EXPECT_TRUE(b.Acquire().allowed);
  b.Failure();
  b.Failure();
  b.Success();  // resets the count
  b.Failure();
  b.Failure();
  EXPECT_EQ(b.state(), BreakerState::kClosed);
  EXPECT_TRUE(b.WouldAllow());
  b.Failure();
  EXPECT_EQ(b.state(), BreakerState::kOpen);
  const auto p = b.Acquire();
  EXPECT_FALSE(p.allowed);
  EXPECT_EQ(p.state, BreakerState::kOpen);
  EXPECT_EQ(p.open_until, now_ + 1000ms);
  EXPECT_FALSE(b.WouldAllow());
}

TEST_F(CircuitBreakerTest, HalfOpenLetsExactlyOneProbeThrough) {
  auto b = Make(1, 1000ms);
  b.Failure();
  now_ += 999ms;
  EXPECT_FALSE(b.Acquire().allowed);
  now_ += 1ms;
  EXPECT_EQ(b.state(), BreakerState::kHalfOpen);
  EXPECT_TRUE(b.WouldAllow());
  const auto probe = b.Acquire();
  EXPECT_TRUE(probe.allowed);
  EXPECT_TRUE(probe.probe);
  const auto second = b.Acquire();
  EXPECT_FALSE(second.allowed);
  EXPECT_EQ(second.state, BreakerState::kHalfOpen);
  EXPECT_FALSE(b.WouldAllow());
  b.Success();
  EXPECT_EQ(b.state(), BreakerState::kClosed);
  EXPECT_TRUE(b.Acquire().allowed);
}

TEST_F(CircuitBreakerTest, AFailedProbeReopensForAFullCoolDown) {
  auto b = Make(2, 500ms);
  b.Failure();
  b.Failure();
  now_ += 600ms;
  ASSERT_TRUE(b.Acquire().probe);
  b.Failure();
  EXPECT_EQ(b.state(), BreakerState::kOpen);
  EXPECT_EQ(b.open_until(), now_ + 500ms);
  now_ += 499ms;
  EXPECT_FALSE(b.Acquire().allowed);
  now_ += 1ms;
  EXPECT_TRUE(b.Acquire().probe);
}

TEST_F(CircuitBreakerTest, AnAbandonedProbeFreesTheSlot) {
  auto b = Make(1, 100ms);
  b.Failure();
  now_ += 100ms;
  const auto probe = b.Acquire();
  ASSERT_TRUE(probe.probe);
  b.Abandon(probe);
  EXPECT_TRUE(b.Acquire().probe);
}

TEST_F(CircuitBreakerTest, ListenerSeesEveryTransition) {
  auto b = Make(1, 100ms);
  std::vector<BreakerState> seen;
  b.SetListener([&](BreakerState s) { seen.push_back(s); });
  b.Failure();
  now_ += 100ms;
  ASSERT_TRUE(b.Acquire().probe);
  b.Success();
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], BreakerState::kOpen);
  EXPECT_EQ(seen[1], BreakerState::kHalfOpen);
  EXPECT_EQ(seen[2], BreakerState::kClosed);
  EXPECT_EQ(BreakerStateName(BreakerState::kHalfOpen), "half_open");
}

TEST_F(CircuitBreakerTest, ZeroFailuresDisablesTheBreaker) {
  auto b = Make(0, 100ms);
  for (int i = 0; i < 10; ++i) b.Failure();
  EXPECT_EQ(b.state(), BreakerState::kClosed);
  EXPECT_TRUE(b.Acquire().allowed);
}

}  // namespace
}  // namespace locomem::agent
