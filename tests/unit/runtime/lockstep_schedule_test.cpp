// LockstepSchedule: when a lockstep tick may run (docs/time.md), without DDS.
#include <gtest/gtest.h>

#include <array>

#include "runtime/lockstep_schedule.hpp"

namespace {

using teleop::runtime::LockstepSchedule;
using TopicCount = LockstepSchedule::TopicCount;

constexpr int64_t kStart = 1'000'000'000;  // run clock of the start [ns]
constexpr int64_t kMs = 1'000'000;

/// The controller's view in seed002: the plant (phase 0) writes the state it reads without delay,
/// the station (phase 0.6 ms) the reference; both at 1 kHz.
LockstepSchedule controller_view(int64_t lead_ns = 20 * kMs) {
  return LockstepSchedule(kStart, {{"plant", kMs, 0}, {"station", kMs, 600'000}},
                          {{"plant", "slave/measured_js", 0}, {"station", "master/measured_cp", 0}}, lead_ns);
}

void report(LockstepSchedule& s, const char* peer, int64_t tick_ns, const char* topic, uint64_t written,
            bool finished = false) {
  const std::array counts{TopicCount{topic, written}};
  s.on_clock(peer, kStart + tick_ns, finished, counts);
}

TEST(LockstepSchedule, FirstTickWaitsOnlyForWritersThatTickedBeforeIt) {
  auto s = controller_view();
  // t = 0.3 ms: the plant's tick at 0 comes first, the station's first tick (0.6 ms) is later.
  const int64_t t = kStart + 300'000;
  EXPECT_FALSE(s.ready(t));
  EXPECT_NE(s.waiting_for(t).find("plant"), std::string::npos) << s.waiting_for(t);
  EXPECT_EQ(s.waiting_for(t).find("station"), std::string::npos) << s.waiting_for(t);
  report(s, "plant", 0, "slave/measured_js", 1);
  EXPECT_FALSE(s.ready(t)) << "the report counts a sample that has not arrived";
  s.on_arrival("slave/measured_js", "");
  EXPECT_TRUE(s.ready(t)) << s.waiting_for(t);
  EXPECT_EQ(s.waiting_for(t), "");
}

TEST(LockstepSchedule, ASampleBeforeItsClockIsNotEnoughWithoutTheClock) {
  auto s = controller_view();
  s.on_arrival("slave/measured_js", "");
  // t = 1.3 ms needs the plant's tick at 1 ms; only the sample of tick 0 is here, and no report.
  EXPECT_FALSE(s.ready(kStart + 1'300'000));
  report(s, "plant", 0, "slave/measured_js", 1);
  EXPECT_FALSE(s.ready(kStart + 1'300'000)) << "the plant's tick at 1 ms is not reported";
  report(s, "plant", kMs, "slave/measured_js", 2);
  report(s, "station", 600'000, "master/measured_cp", 1);
  s.on_arrival("slave/measured_js", "");
  EXPECT_FALSE(s.ready(kStart + 1'300'000)) << "the station's sample of 0.6 ms is counted but missing";
  s.on_arrival("master/measured_cp", "");
  EXPECT_TRUE(s.ready(kStart + 1'300'000)) << s.waiting_for(kStart + 1'300'000);
}

TEST(LockstepSchedule, ALinkDelayIsLookahead) {
  // The plant reads the command 500 ms late: its tick at t needs the controller's ticks <= t - 500 ms.
  LockstepSchedule s(kStart, {{"controller", kMs, 300'000}}, {{"controller", "slave/servo_jf", 500 * kMs}},
                     /*lead*/ 1000 * kMs);
  EXPECT_TRUE(s.ready(kStart + 500 * kMs)) << "no controller tick at or before 0 s";
  EXPECT_FALSE(s.ready(kStart + 501 * kMs)) << "the controller's tick at 0.3 ms is due";
  report(s, "controller", 300'000, "slave/servo_jf", 1);
  s.on_arrival("slave/servo_jf", "");
  EXPECT_TRUE(s.ready(kStart + 501 * kMs));
}

TEST(LockstepSchedule, NoServiceRunsMoreThanMaxLeadAheadOfAnother) {
  // The station reads nothing, but may not outrun the controller by more than 5 ms.
  LockstepSchedule s(kStart, {{"controller", kMs, 300'000}}, {}, 5 * kMs);
  EXPECT_TRUE(s.ready(kStart + 5 * kMs));
  EXPECT_FALSE(s.ready(kStart + 6 * kMs));
  EXPECT_NE(s.waiting_for(kStart + 6 * kMs).find("catch up"), std::string::npos);
  s.on_clock("controller", kStart + 1'300'000, false, {});
  EXPECT_TRUE(s.ready(kStart + 6 * kMs));
}

TEST(LockstepSchedule, AFinishedWriterIsWaitedForOnlyUpToItsLastCount) {
  auto s = controller_view();
  report(s, "plant", 5 * kMs, "slave/measured_js", 6, /*finished=*/true);
  report(s, "station", 5 * kMs + 600'000, "master/measured_cp", 6, /*finished=*/true);
  for (int i = 0; i < 6; ++i) s.on_arrival("slave/measured_js", "");
  EXPECT_FALSE(s.ready(kStart + 9 * kMs)) << "the station's six samples are not all here";
  EXPECT_FALSE(s.all_received());
  for (int i = 0; i < 6; ++i) s.on_arrival("master/measured_cp", "");
  EXPECT_TRUE(s.ready(kStart + 9 * kMs));
  EXPECT_TRUE(s.all_finished());
  EXPECT_TRUE(s.all_received());
}

TEST(LockstepSchedule, ArrivalsAreCountedPerWritingServiceOnSharedTopics) {
  // Replies of two responders on one topic: each responder's count is its own.
  LockstepSchedule s(kStart, {{"plant", kMs, 0}, {"plant2", kMs, 0}},
                     {{"plant", "delay/reply", 0}, {"plant2", "delay/reply", 0}}, 20 * kMs);
  report(s, "plant", 0, "delay/reply", 1);
  report(s, "plant2", 0, "delay/reply", 1);
  s.on_arrival("delay/reply", "plant");
  s.on_arrival("delay/reply", "plant");  // not plant2's
  s.on_arrival("delay/reply", "someone_else");
  EXPECT_FALSE(s.ready(kStart + 200'000));
  s.on_arrival("delay/reply", "plant2");
  EXPECT_TRUE(s.ready(kStart + 200'000));
}

TEST(LockstepSchedule, RefusesAnInputFromNoPeerAndAnInvalidGrid) {
  EXPECT_THROW(LockstepSchedule(kStart, {{"plant", kMs, 0}}, {{"ghost", "x", 0}}, kMs), std::invalid_argument);
  EXPECT_THROW(LockstepSchedule(kStart, {{"plant", kMs, kMs}}, {}, kMs), std::invalid_argument);
  EXPECT_THROW(LockstepSchedule(kStart, {{"plant", 0, 0}}, {}, kMs), std::invalid_argument);
}

TEST(LockstepSchedule, AnOlderReportChangesNothing) {
  auto s = controller_view();
  report(s, "plant", 3 * kMs, "slave/measured_js", 4);
  report(s, "plant", 1 * kMs, "slave/measured_js", 2);
  for (int i = 0; i < 2; ++i) s.on_arrival("slave/measured_js", "");
  report(s, "station", 2 * kMs + 600'000, "master/measured_cp", 0);
  EXPECT_FALSE(s.ready(kStart + 3'300'000)) << "the newer report counts 4 samples";
}

}  // namespace
