#include "locomem/loadgen/schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace locomem::loadgen {
namespace {

ScheduleConfig Config(int sessions, double rate, double duration, double warmup = 0,
                      std::optional<std::int64_t> count = std::nullopt) {
  ScheduleConfig c;
  c.sessions = sessions;
  c.rate_per_session = rate;
  c.duration_s = duration;
  c.warmup_s = warmup;
  c.count = count;
  return c;
}

TEST(Schedule, TargetScenarioSizes) {
  // 200 sessions x 0.5 events/s for 60 s = 100 events/s, 6000 events.
  const Schedule s(Config(200, 0.5, 60));
  EXPECT_DOUBLE_EQ(s.total_rate(), 100.0);
  EXPECT_EQ(s.size(), 6000);
  EXPECT_EQ(s.measured_size(), 6000);
}

TEST(Schedule, EverySessionSendsAtItsRateStaggered) {
  const Schedule s(Config(4, 2.0, 3));  // 8 events/s total, 24 events
  ASSERT_EQ(s.size(), 24);
  std::map<int, std::vector<Slot>> by_session;
  for (std::int64_t k = 0; k < s.size(); ++k) {
    const Slot slot = *s.At(k);
    EXPECT_EQ(slot.index, k);
    EXPECT_NEAR(slot.offset_s, static_cast<double>(k) / 8.0, 1e-12);
    by_session[slot.session].push_back(slot);
  }
  ASSERT_EQ(by_session.size(), 4u);
  for (const auto& [session, slots] : by_session) {
    ASSERT_EQ(slots.size(), 6u);
    for (std::size_t i = 0; i < slots.size(); ++i) {
      EXPECT_EQ(slots[i].sequence, static_cast<std::int64_t>(i));
      EXPECT_NEAR(slots[i].offset_s, session / 8.0 + static_cast<double>(i) * 0.5, 1e-12);  // 1/rate apart
    }
  }
  EXPECT_FALSE(s.At(24).has_value());
  EXPECT_FALSE(s.At(-1).has_value());
}

TEST(Schedule, WarmupEventsAreNotMeasured) {
  const Schedule s(Config(10, 1.0, 5, 2));  // 10 events/s for 7 s
  EXPECT_EQ(s.size(), 70);
  EXPECT_EQ(s.measured_size(), 50);
  EXPECT_FALSE(s.At(19)->measured);
  EXPECT_TRUE(s.At(20)->measured);
  EXPECT_DOUBLE_EQ(s.At(20)->offset_s, 2.0);
}

TEST(Schedule, CountCapsTheRun) {
  const Schedule s(Config(3, 10.0, 100, 0, 7));
  EXPECT_EQ(s.size(), 7);
  EXPECT_EQ(s.At(6)->session, 0);
  EXPECT_EQ(s.At(6)->sequence, 2);
}

TEST(Schedule, FractionalRatesRoundTheEndExclusively) {
  // 3 events/s for 1 s: due at 0, 1/3, 2/3 (not at 1.0 = the end).
  EXPECT_EQ(Schedule(Config(1, 3.0, 1.0)).size(), 3);
  // 0.1 events/s total for 25 s: due at 0, 10, 20.
  EXPECT_EQ(Schedule(Config(1, 0.1, 25.0)).size(), 3);
  // Rounding: 0.1 * 30 = 3.0000000000000004 must still give 3 events (0, 10, 20).
  EXPECT_EQ(Schedule(Config(1, 0.1, 30.0)).size(), 3);
}

TEST(Schedule, ValidationNamesTheField) {
  EXPECT_TRUE(ValidateSchedule(Config(1, 1, 1)).ok());
  const Status bad_sessions = ValidateSchedule(Config(0, 1, 1));
  EXPECT_EQ(bad_sessions.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_sessions.message().find("sessions"), std::string::npos);
  EXPECT_NE(ValidateSchedule(Config(1, 0, 1)).message().find("rate"), std::string::npos);
  EXPECT_NE(ValidateSchedule(Config(1, NAN, 1)).message().find("rate"), std::string::npos);
  EXPECT_NE(ValidateSchedule(Config(1, 1, -1)).message().find("duration"), std::string::npos);
  EXPECT_NE(ValidateSchedule(Config(1, 1, 1, -1)).message().find("warmup"), std::string::npos);
  EXPECT_NE(ValidateSchedule(Config(1, 1, 1, 0, 0)).message().find("count"), std::string::npos);
  EXPECT_FALSE(ValidateSchedule(Config(100000, 1000, 1e6)).ok());
  EXPECT_TRUE(ValidateSchedule(Config(100000, 1000, 1e6, 0, 1000)).ok());
}

}  // namespace
}  // namespace locomem::loadgen
