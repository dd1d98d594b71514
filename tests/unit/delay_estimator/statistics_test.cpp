// LinkDelayEstimator: windowed statistics (constant, step, outlier, uniform jitter), nearest-rank
// percentiles, the time window. Synthetic time stamps only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_estimator/estimator_core.hpp"
#include "estimator_test_util.hpp"

namespace teleop::delay_estimator {
namespace {

using namespace teleop::delay_estimator::test;

TEST(LinkDelayEstimatorTest, ConstantDelaysGiveEqualStatisticsAndNoJitter) {
  for (const int64_t forward_ms : {5, 50, 500}) {
    SCOPED_TRACE(forward_ms);
    LinkDelayEstimator est{EstimatorSettings{}};
    Simulation sim(est, 0);
    const Path path{forward_ms * kMs, 100 * kUs};
    int64_t last_arrival = 0;
    sim.run_link(1 * kS, 4 * kS, 10 * kMs, [&](int64_t) { return path; },
                 [&](ProbeKind, int64_t t4) { last_arrival = t4; });
    const DelayEstimate e = est.estimate(last_arrival);
    ASSERT_TRUE(e.valid);
    const double d = static_cast<double>(forward_ms) * 1e-3;
    EXPECT_EQ(e.forward.samples, 50u);  // 0.5 s window at 100 Hz
    EXPECT_NEAR(e.forward.p50_s, d, kOneUs);
    EXPECT_NEAR(e.forward.mean_s, d, kOneUs);
    EXPECT_NEAR(e.forward.max_s, d, kOneUs);
    EXPECT_NEAR(e.forward.min_s, d, kOneUs);
    EXPECT_NEAR(e.forward.p99_s, d, kOneUs);
    EXPECT_NEAR(e.one_way_bound_s, d, kOneUs);
    EXPECT_EQ(e.forward.jitter_s, 0.0);
    EXPECT_EQ(e.rtt.jitter_s, 0.0);
    EXPECT_NEAR(e.rtt.p50_s, d + 1e-4, kOneUs);
    EXPECT_EQ(e.sent, 300);
    EXPECT_EQ(e.received, 300);
    EXPECT_EQ(e.lost, 0);
  }
}

/// Probe-arrival time after the step at which forward p50 first comes within 2 % of 200 ms [s],
/// for forward 50 ms before t1 = 5 s and 200 ms from then on, backward 0.1 ms, probes at 100 Hz.
double settling_time_after_step_s(double window_s) {
  constexpr int64_t kStepNs = 5 * kS;
  EstimatorSettings s;
  s.window_s = window_s;
  LinkDelayEstimator est{s};
  Simulation sim(est, 0);
  double settled_at_s = -1;
  sim.run_link(
      0, 8 * kS, 10 * kMs,
      [](int64_t t1) { return Path{t1 < kStepNs ? 50 * kMs : 200 * kMs, 100 * kUs}; },
      [&](ProbeKind, int64_t t4) {
        if (settled_at_s >= 0 || t4 < kStepNs) return;
        const DelayEstimate e = est.estimate(t4);
        if (std::abs(e.forward.p50_s - 0.200) <= 0.02 * 0.200) settled_at_s = static_cast<double>(t4 - kStepNs) * 1e-9;
      });
  return settled_at_s;
}

TEST(LinkDelayEstimatorTest, StepInDelayIsTrackedWithinHalfAWindowPlusTheNewDelay) {
  for (const double window_s : {0.25, 0.5, 1.0}) {
    SCOPED_TRACE(window_s);
    const double settled_s = settling_time_after_step_s(window_s);
    std::cout << "[ step 50->200 ms ] window_s = " << window_s << ": forward p50 within 2 % of 200 ms "
              << settled_s << " s after the step\n";
    RecordProperty("settling_s_window_" + std::to_string(static_cast<int>(window_s * 1000)) + "ms",
                   std::to_string(settled_s));
    ASSERT_GT(settled_s, 0) << "never settled";
    EXPECT_LT(settled_s, 1.0);
    // The first new sample arrives 200.1 ms after the step; p50 switches once new samples are the
    // majority of the window. Nothing arrives for 150 ms (200 - 50) after the last old sample, so
    // that takes (window_s - 0.15) / 2 more, within one probe period: below window_s / 2 + 200 ms.
    EXPECT_GE(settled_s, 0.2001);
    EXPECT_NEAR(settled_s, 0.2001 + (window_s - 0.15) / 2, 0.015);
    EXPECT_LE(settled_s, window_s / 2 + 0.2001);
    if (window_s == 0.5) {
      EXPECT_GE(settled_s, 0.2);
      EXPECT_LE(settled_s, 0.6);
    }
  }
}

TEST(LinkDelayEstimatorTest, SingleOutlierMovesMaxAndBoundButNotMedian) {
  constexpr int64_t kOutlierT1 = 3 * kS;
  LinkDelayEstimator est{EstimatorSettings{}};
  Simulation sim(est, 0);
  DelayEstimate before, with_outlier, after;
  sim.run_link(
      1 * kS, 6 * kS, 10 * kMs,
      [](int64_t t1) { return Path{t1 == kOutlierT1 ? 1 * kS : 50 * kMs, 100 * kUs}; },
      [&](ProbeKind, int64_t t4) {
        const int64_t outlier_arrival = kOutlierT1 + 1 * kS + 100 * kUs + Simulation::kTurnaroundNs;
        if (t4 < outlier_arrival) before = est.estimate(t4);
        if (t4 == outlier_arrival) with_outlier = est.estimate(t4);
        if (t4 < outlier_arrival + 1 * kS) after = est.estimate(t4);  // window has passed it
      });
  ASSERT_TRUE(with_outlier.valid);
  EXPECT_NEAR(before.forward.max_s, 0.050, kOneUs);
  EXPECT_NEAR(with_outlier.forward.p50_s, 0.050, kOneUs);
  EXPECT_EQ(with_outlier.forward.p50_s, before.forward.p50_s);
  EXPECT_NEAR(with_outlier.forward.max_s, 1.0, kOneUs);
  EXPECT_NEAR(with_outlier.one_way_bound_s, 1.0, kOneUs);
  EXPECT_GT(with_outlier.forward.mean_s, 0.060);  // a mean is dragged along, the median is not
  EXPECT_GT(with_outlier.forward.jitter_s, 0.0);
  EXPECT_NEAR(after.forward.max_s, 0.050, kOneUs);
  EXPECT_NEAR(after.one_way_bound_s, 0.050, kOneUs);
}

TEST(LinkDelayEstimatorTest, PercentilesAreNearestRank) {
  // Forward delays 1..n ms, answered in a shuffled order: nearest rank ceil(p / 100 * n).
  struct Case {
    int64_t n;
    double p50_ms, p99_ms;
  };
  for (const Case c : {Case{10, 5, 10}, Case{100, 50, 99}, Case{101, 51, 100}, Case{1, 1, 1}}) {
    SCOPED_TRACE(c.n);
    EstimatorSettings s;
    s.window_s = 100.0;
    LinkDelayEstimator est{s};
    std::vector<int64_t> delays_ms;
    for (int64_t i = 1; i <= c.n; ++i) delays_ms.push_back(i);
    std::shuffle(delays_ms.begin(), delays_ms.end(), std::mt19937_64(3));
    int64_t t = 1 * kS;
    for (const int64_t d : delays_ms) {
      const uint64_t seq = est.make_probe(ProbeKind::link, t);
      ASSERT_EQ(est.on_reply(seq, t, t + d * kMs, t + d * kMs, t + d * kMs), ReplyVerdict::accepted);
      t += 200 * kMs;
    }
    const DelayEstimate e = est.estimate(t);
    EXPECT_EQ(e.forward.samples, static_cast<std::size_t>(c.n));
    EXPECT_NEAR(e.forward.p50_s, c.p50_ms * 1e-3, 1e-12);
    EXPECT_NEAR(e.forward.p99_s, c.p99_ms * 1e-3, 1e-12);
    EXPECT_NEAR(e.forward.mean_s, (static_cast<double>(c.n) + 1) / 2 * 1e-3, 1e-12);
    EXPECT_NEAR(e.forward.min_s, 1e-3, 1e-12);
  }
}

TEST(LinkDelayEstimatorTest, TimeWindowExcludesOldAndFutureSamples) {
  EstimatorSettings s;
  s.window_s = 0.5;
  LinkDelayEstimator est{s};
  // Arrivals at 1.0 s (10 ms forward) and 1.4 s (20 ms forward).
  for (const auto& [t4, fwd] : {std::pair{1'000 * kMs, 10 * kMs}, std::pair{1'400 * kMs, 20 * kMs}}) {
    const int64_t t1 = t4 - fwd - kMs;
    const uint64_t seq = est.make_probe(ProbeKind::link, t1);
    ASSERT_EQ(est.on_reply(seq, t1, t1 + fwd, t1 + fwd, t4), ReplyVerdict::accepted);
  }
  EXPECT_EQ(est.estimate(1'200 * kMs).forward.samples, 1u);  // 1.4 s is in the future
  EXPECT_EQ(est.estimate(1'450 * kMs).forward.samples, 2u);
  EXPECT_EQ(est.estimate(1'500 * kMs).forward.samples, 1u);  // (1.0, 1.5]: 1.0 s just left
  EXPECT_NEAR(est.estimate(1'500 * kMs).forward.p50_s, 0.020, 1e-12);
  est.expire(1'500 * kMs);
  EXPECT_EQ(est.estimate(1'450 * kMs).forward.samples, 1u);  // expire forgot the 1.0 s sample
  EXPECT_FALSE(est.estimate(1'900 * kMs).valid);
}

TEST(LinkDelayEstimatorTest, UniformJitterGivesCentredMedianAndPositiveJitter) {
  EstimatorSettings s;
  s.window_s = 10.0;  // ~1000 samples, so the sample median is within 0.5 ms of the true one
  LinkDelayEstimator est{s};
  Simulation sim(est, 0);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> forward_ns(45 * kMs, 55 * kMs);
  int64_t last_arrival = 0;
  // Jitter larger than the probe period: replies arrive out of order.
  sim.run_link(1 * kS, 12 * kS, 10 * kMs, [&](int64_t) { return Path{forward_ns(rng), 100 * kUs}; },
               [&](ProbeKind, int64_t t4) { last_arrival = t4; });
  const DelayEstimate e = est.estimate(last_arrival);
  ASSERT_TRUE(e.valid);
  EXPECT_GT(e.forward.samples, 900u);
  EXPECT_NEAR(e.forward.p50_s, 0.050, 0.0005);
  EXPECT_NEAR(e.forward.mean_s, 0.050, 0.0005);
  EXPECT_GE(e.forward.min_s, 0.045);
  EXPECT_LE(e.forward.max_s, 0.055);
  EXPECT_LE(e.forward.p99_s, e.forward.max_s);
  EXPECT_GT(e.forward.p99_s, e.forward.p50_s);
  // Consecutive delays are (nearly) independent uniform draws of width w = 10 ms, so the jitter
  // estimates E|X - Y| = w / 3 = 3.33 ms.
  std::cout << "[ uniform 45-55 ms ] forward p50 " << e.forward.p50_s << " s, jitter " << e.forward.jitter_s
            << " s, p99 " << e.forward.p99_s << " s, max " << e.forward.max_s << " s\n";
  EXPECT_GT(e.forward.jitter_s, 0.0);
  EXPECT_NEAR(e.forward.jitter_s, 0.010 / 3, 0.0003);
  EXPECT_NEAR(e.one_way_bound_s, e.forward.max_s, 1e-12);
}

}  // namespace
}  // namespace teleop::delay_estimator
