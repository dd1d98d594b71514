// LoopStats on synthetic wake times (exact, no clock involved) and PeriodicLoop tick counting.
// The loop tests assert counts and index arithmetic only: this machine is too noisy for timing bounds.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "runtime/clock.hpp"
#include "runtime/loop_stats.hpp"
#include "runtime/periodic_loop.hpp"

namespace teleop::runtime {
namespace {

constexpr int64_t kUs = 1000;
constexpr int64_t kMs = 1'000'000;

/// Feeds wakes separated by the given periods [ns], starting at t0.
void feed(LoopStats& s, const std::vector<int64_t>& periods_ns, int64_t t0 = 5 * kMs) {
  int64_t t = t0;
  s.record_wake(t);
  for (auto p : periods_ns) {
    t += p;
    s.record_wake(t);
  }
}

TEST(LoopStats, EmptyAndSingleTick) {
  LoopStats s(kMs);
  EXPECT_EQ(s.ticks(), 0);
  EXPECT_EQ(s.rate_hz(), 0.0);
  EXPECT_EQ(s.jitter_percentile_us(99), 0.0);
  EXPECT_EQ(s.jitter_max_us(), 0.0);
  s.record_wake(123 * kMs);
  EXPECT_EQ(s.ticks(), 1);
  EXPECT_EQ(s.rate_hz(), 0.0);  // a rate needs two wakes
  EXPECT_EQ(s.jitter_percentile_us(50), 0.0);
  EXPECT_EQ(s.nominal_period_ns(), kMs);
}

TEST(LoopStats, WakeLatencyIsWakeMinusDeadline) {
  // 98 wakes 20 us after their deadline, one 2 ms late, one early (counted as 0).
  LoopStats s(kMs);
  EXPECT_EQ(s.wake_latency_percentile_us(99), 0.0);
  for (int64_t i = 0; i < 98; ++i) s.record_wake(i * kMs + 20 * kUs, i * kMs);
  s.record_wake(98 * kMs + 2 * kMs, 98 * kMs);
  s.record_wake(99 * kMs - 5 * kUs, 99 * kMs);
  EXPECT_EQ(s.wake_latency_percentile_us(50), 20.0);
  EXPECT_EQ(s.wake_latency_percentile_us(100), 2000.0);
  EXPECT_EQ(s.wake_latency_max_us(), 2000.0);
  EXPECT_EQ(s.wake_latency_percentile_us(0), 0.0);
  // Without deadlines only the jitter is recorded.
  LoopStats no_deadline(kMs);
  no_deadline.record_wake(3 * kMs);
  EXPECT_EQ(no_deadline.wake_latency_max_us(), 0.0);
}

TEST(LoopStats, PercentilesOfFewLatePeriods) {
  // 97 exact periods and 3 of 1500 us: 100 jitter samples, 97 x 0 us and 3 x 500 us.
  std::vector<int64_t> periods(97, 1000 * kUs);
  periods.insert(periods.begin() + 10, 1500 * kUs);
  periods.insert(periods.begin() + 50, 1500 * kUs);
  periods.push_back(1500 * kUs);
  LoopStats s(kMs);
  feed(s, periods);
  EXPECT_EQ(s.ticks(), 101);
  EXPECT_EQ(s.jitter_percentile_us(0), 0.0);
  EXPECT_EQ(s.jitter_percentile_us(50), 0.0);
  EXPECT_EQ(s.jitter_percentile_us(97), 0.0);   // rank floor(0.97 * 99) = 96: still an exact period
  EXPECT_EQ(s.jitter_percentile_us(99), 500.0);  // rank floor(0.99 * 99) = 98: a late one
  EXPECT_EQ(s.jitter_percentile_us(100), 500.0);
  EXPECT_EQ(s.jitter_max_us(), 500.0);
  // 100 periods over 97 ms + 4.5 ms.
  EXPECT_NEAR(s.rate_hz(), 100.0 / 0.1015, 1e-9);
}

TEST(LoopStats, EarlyWakesCountAsJitterToo) {
  // |period - nominal|: a 700 us period is 300 us of jitter, like a 1300 us one.
  LoopStats s(kMs);
  feed(s, {700 * kUs, 1300 * kUs, 1000 * kUs, 1000 * kUs});
  EXPECT_EQ(s.jitter_max_us(), 300.0);
  EXPECT_EQ(s.jitter_percentile_us(100), 300.0);
  EXPECT_EQ(s.jitter_percentile_us(0), 0.0);
  // Ranks over 4 samples {0, 0, 300, 300}: p50 -> rank 1 -> 0; p67 -> rank 2 -> 300.
  EXPECT_EQ(s.jitter_percentile_us(50), 0.0);
  EXPECT_EQ(s.jitter_percentile_us(67), 300.0);
}

TEST(LoopStats, MaxIsExactWhilePercentilesUse1usBinsBelowAMillisecond) {
  LoopStats s(kMs);
  feed(s, {1000 * kUs + 1500, 1000 * kUs + 999});  // 1.5 us and 0.999 us of jitter
  EXPECT_DOUBLE_EQ(s.jitter_max_us(), 1.5);
  EXPECT_EQ(s.jitter_percentile_us(100), 1.0);  // lower edge of the 1 us bin
  EXPECT_EQ(s.jitter_percentile_us(0), 0.0);
}

TEST(LoopStats, HugeJitterLandsInLastBin) {
  LoopStats s(kMs);
  feed(s, {250 * kMs});
  EXPECT_DOUBLE_EQ(s.jitter_max_us(), 249'000.0);
  EXPECT_EQ(s.jitter_percentile_us(100), 99'328.0);  // the bin of 100 ms: [97 * 1024, 98 * 1024) us
}

TEST(LoopStats, AboveOneMillisecondPercentilesAreTheirBinsLowerEdgeAtMostOnePointSixPercentLow) {
  // Below 1024 us every microsecond has its bin; above, 64 bins per octave.
  for (const int64_t us : {1023L, 1024L, 1025L, 1040L, 2000L, 2047L, 2048L, 2600L, 9999L, 65'535L, 65'536L, 99'999L}) {
    LoopStats s(kMs);
    s.record_wake(0, 0);
    s.record_wake(kMs + us * kUs, kMs);  // wake-up latency `us`, jitter `us`
    const double reported = s.wake_latency_percentile_us(100);
    EXPECT_LE(reported, static_cast<double>(us)) << us;
    EXPECT_GE(reported, static_cast<double>(us) * (1.0 - 1.0 / 64.0)) << us;
    if (us < 1024) {
      EXPECT_EQ(reported, static_cast<double>(us));
    }
    EXPECT_EQ(s.jitter_percentile_us(100), reported) << us;
    EXPECT_DOUBLE_EQ(s.wake_latency_max_us(), static_cast<double>(us));  // the max stays exact
  }
  // Bins do not overlap: the reported edge never decreases as the value grows, and two values an
  // octave's sixty-fourth apart fall in different bins.
  double previous = -1;
  for (int64_t us = 0; us <= 100'000; us += 7) {
    LoopStats s(kMs);
    s.record_wake(0, 0);
    s.record_wake(kMs + us * kUs, kMs);
    const double reported = s.wake_latency_percentile_us(100);
    ASSERT_GE(reported, previous) << us;
    previous = reported;
  }
  LoopStats a(kMs), b(kMs);
  a.record_wake(0, 0);
  a.record_wake(kMs + 4096 * kUs, kMs);
  b.record_wake(0, 0);
  b.record_wake(kMs + 4160 * kUs, kMs);  // 4096 + 4096 / 64
  EXPECT_EQ(a.wake_latency_percentile_us(100), 4096.0);
  EXPECT_EQ(b.wake_latency_percentile_us(100), 4160.0);
}

TEST(LoopStats, PercentileArgumentIsClamped) {
  LoopStats s(kMs);
  feed(s, {1000 * kUs, 1200 * kUs});
  EXPECT_EQ(s.jitter_percentile_us(-5), 0.0);
  EXPECT_EQ(s.jitter_percentile_us(250), 200.0);
}

TEST(LoopStats, RateOfSteadyLoop) {
  LoopStats s(2 * kMs);  // 500 Hz nominal
  feed(s, std::vector<int64_t>(1000, 2 * kMs));
  EXPECT_DOUBLE_EQ(s.rate_hz(), 500.0);
  EXPECT_EQ(s.jitter_max_us(), 0.0);
}

TEST(LoopStats, OverrunsAndSkippedDeadlines) {
  LoopStats s(kMs);
  s.record_overrun(0);
  s.record_overrun(3);
  s.record_overrun(1);
  EXPECT_EQ(s.overruns(), 3);
  EXPECT_EQ(s.skipped_deadlines(), 4);
}

// ------------------------------------------------------------------------------- PeriodicLoop

TEST(PeriodicLoop, RejectsBadRates) {
  EXPECT_THROW(PeriodicLoop(0.0), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop(-1000.0), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop(std::nan("")), std::invalid_argument);
  EXPECT_EQ(PeriodicLoop(1000.0).period_ns(), kMs);
  EXPECT_EQ(PeriodicLoop(3.0).period_ns(), 333'333'333);
}

TEST(PeriodicLoop, RunsEveryDeadlineOfAShortRun) {
  PeriodicLoop loop(1000.0);
  std::atomic<bool> stop{false};
  std::vector<Tick> ticks;
  ticks.reserve(400);
  const int64_t start = wall_time_ns() + 20 * kMs;
  const int64_t ran = loop.run(start, 0.2, stop, [&](const Tick& t) { ticks.push_back(t); });

  ASSERT_EQ(ran, static_cast<int64_t>(ticks.size()));
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(loop.stats().ticks(), ran);
  // Deadlines 0, 1 ms, ..., 200 ms: 201 of them. Every one either ran or was skipped after an
  // overrun (then the ticks' steps account for it); on an undisturbed run all 201 ran.
  EXPECT_EQ(ticks.front().index, 0);
  EXPECT_EQ(ticks.front().steps, 0);  // nothing elapsed before the first tick
  EXPECT_LE(ticks.back().index, 200);
  int64_t steps = 0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    steps += ticks[i].steps;
    EXPECT_DOUBLE_EQ(ticks[i].time_s, static_cast<double>(ticks[i].index) * 1e-3);
    if (i > 0) {
      EXPECT_GT(ticks[i].index, ticks[i - 1].index);
      EXPECT_EQ(ticks[i].steps, ticks[i].index - ticks[i - 1].index);
    }
  }
  EXPECT_EQ(steps, ticks.back().index);
  EXPECT_GE(ran + loop.stats().skipped_deadlines(), 201);
  EXPECT_LE(ran, 201);
  if (loop.stats().skipped_deadlines() == 0) {
    EXPECT_EQ(ran, 201);
  }
  // The first tick does not run before the requested start (2 ms of slack for the wall/monotonic mapping).
  EXPECT_GE(ticks.front().wall_time_ns, start - 2 * kMs);
  std::cout << "[ loop ] ran " << ran << " ticks, overruns " << loop.stats().overruns() << ", skipped "
            << loop.stats().skipped_deadlines() << ", p99 jitter " << loop.stats().jitter_percentile_us(99) << " us\n";
}

TEST(PeriodicLoop, StopFlagEndsTheRunAfterTheCurrentTick) {
  PeriodicLoop loop(1000.0);
  std::atomic<bool> stop{false};
  int64_t calls = 0;
  const int64_t ran = loop.run(wall_time_ns(), 10.0, stop, [&](const Tick&) {
    if (++calls == 10) stop = true;
  });
  EXPECT_EQ(ran, 10);
  EXPECT_EQ(calls, 10);
}

TEST(PeriodicLoop, StopBeforeStartRunsNothing) {
  PeriodicLoop loop(1000.0);
  std::atomic<bool> stop{true};
  int64_t calls = 0;
  EXPECT_EQ(loop.run(wall_time_ns(), 1.0, stop, [&](const Tick&) { ++calls; }), 0);
  EXPECT_EQ(calls, 0);
}

TEST(PeriodicLoop, ZeroDurationRunsOneTick) {
  PeriodicLoop loop(500.0);
  std::atomic<bool> stop{false};
  std::vector<int64_t> indices;
  EXPECT_EQ(loop.run(wall_time_ns(), 0.0, stop, [&](const Tick& t) { indices.push_back(t.index); }), 1);
  EXPECT_EQ(indices, (std::vector<int64_t>{0}));
}

TEST(PeriodicLoop, SlowBodySkipsDeadlinesInsteadOfBursting) {
  // A body that takes ~3.5 periods (busy-waits on the monotonic clock): each tick overruns and skips
  // whole deadlines; steps tell the body how many periods passed.
  PeriodicLoop loop(1000.0);
  std::atomic<bool> stop{false};
  std::vector<Tick> ticks;
  const int64_t ran = loop.run(wall_time_ns(), 0.1, stop, [&](const Tick& t) {
    ticks.push_back(t);
    const int64_t until = monotonic_ns() + 3500 * kUs;
    while (monotonic_ns() < until) {
    }
  });
  ASSERT_GE(ran, 2);
  EXPECT_EQ(loop.stats().overruns(), ran);  // every tick ended after its next deadline
  EXPECT_GT(loop.stats().skipped_deadlines(), 0);
  EXPECT_LT(ran, 101);
  for (std::size_t i = 1; i < ticks.size(); ++i) EXPECT_GE(ticks[i].steps, 3) << "tick " << i;
  EXPECT_GE(ran + loop.stats().skipped_deadlines(), 101);
}

}  // namespace
}  // namespace teleop::runtime
