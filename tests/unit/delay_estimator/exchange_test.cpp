// LinkDelayEstimator: NTP exchange arithmetic against hand-computed values and the min-delay clock
// filter. Synthetic time stamps only.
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

TEST(LinkDelayEstimatorTest, SingleExchangesMatchHandComputedValues) {
  LinkDelayEstimator est{EstimatorSettings{}};
  // Responder 7 s ahead; forward 30 ms, backward 10 ms, turnaround 2 ms (asymmetric path).
  //   t1 = 1.000 s, t2 = 8.030 s, t3 = 8.032 s, t4 = 1.042 s
  //   rtt = (t4 - t1) - (t3 - t2) = 42 - 2 = 40 ms
  //   theta = ((t2 - t1) + (t3 - t4)) / 2 = (7.030 + 6.990) / 2 = 7.010 s: NTP cannot see the
  //   asymmetry, it biases theta by (30 - 10) / 2 = 10 ms.
  const uint64_t clock_seq = est.make_probe(ProbeKind::clock, 1'000 * kMs);
  EXPECT_EQ(clock_seq, 1u);
  ASSERT_EQ(est.on_reply(clock_seq, 1'000 * kMs, 8'030 * kMs, 8'032 * kMs, 1'042 * kMs), ReplyVerdict::accepted);
  EXPECT_EQ(est.offset_ns(), 7'010 * kMs);

  // A link probe on the same path: forward = (t2 - t1) - theta = 7.030 - 7.010 = 20 ms,
  // backward = (t4 - t3) + theta = -6.990 + 7.010 = 20 ms.
  const uint64_t link_seq = est.make_probe(ProbeKind::link, 2'000 * kMs);
  EXPECT_EQ(link_seq, 2u);
  ASSERT_EQ(est.on_reply(link_seq, 2'000 * kMs, 9'030 * kMs, 9'032 * kMs, 2'042 * kMs), ReplyVerdict::accepted);

  const DelayEstimate e = est.estimate(2'042 * kMs);
  ASSERT_TRUE(e.valid);
  EXPECT_TRUE(e.offset_measured);
  EXPECT_NEAR(e.offset_s, 7.010, 1e-9);
  EXPECT_NEAR(e.offset_rtt_s, 0.040, 1e-12);
  EXPECT_EQ(e.rtt.samples, 1u);
  EXPECT_NEAR(e.rtt.p50_s, 0.040, 1e-12);
  EXPECT_NEAR(e.forward.p50_s, 0.020, 1e-12);
  EXPECT_NEAR(e.backward.p50_s, 0.020, 1e-12);
  EXPECT_EQ(e.rtt.jitter_s, 0.0);
  EXPECT_NEAR(e.one_way_bound_s, 0.020, 1e-12);
  EXPECT_EQ(e.sent, 2);
  EXPECT_EQ(e.received, 2);
  EXPECT_EQ(e.lost, 0);
  EXPECT_EQ(e.rejected, 0);
  EXPECT_EQ(est.outstanding(), 0u);
}

TEST(LinkDelayEstimatorTest, BeforeAnyClockProbeOffsetIsAssumedZeroOrForwardIsWithheld) {
  // Same link exchange as above (responder 7 s ahead), but no clock probe yet.
  for (const bool assume_synchronized : {true, false}) {
    SCOPED_TRACE(assume_synchronized);
    EstimatorSettings s;
    s.assume_synchronized_clocks_until_measured = assume_synchronized;
    LinkDelayEstimator est{s};
    const uint64_t seq = est.make_probe(ProbeKind::link, 1'000 * kMs);
    ASSERT_EQ(est.on_reply(seq, 1'000 * kMs, 8'030 * kMs, 8'032 * kMs, 1'042 * kMs), ReplyVerdict::accepted);
    const DelayEstimate e = est.estimate(1'042 * kMs);
    ASSERT_TRUE(e.valid);
    EXPECT_FALSE(e.offset_measured);
    EXPECT_EQ(e.offset_s, 0.0);
    EXPECT_NEAR(e.rtt.p50_s, 0.040, 1e-12);
    // With theta_hat = 0 the 7 s offset shows as forward delay; the bound still never exceeds rtt.
    EXPECT_NEAR(e.one_way_bound_s, 0.040, 1e-12);
    if (assume_synchronized) {
      EXPECT_NEAR(e.forward.p50_s, 7.030, 1e-9);
      EXPECT_NEAR(e.backward.p50_s, -6.990, 1e-9);
    } else {
      EXPECT_EQ(e.forward.samples, 0u);
      EXPECT_EQ(e.backward.samples, 0u);
    }
  }
}

TEST(LinkDelayEstimatorTest, MinDelayFilterTakesOffsetFromLeastDelayedClockProbe) {
  constexpr int64_t kOffsetNs = 30 * kMs;
  LinkDelayEstimator est{EstimatorSettings{}};
  Simulation sim(est, kOffsetNs);
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int64_t> symmetric_ns(50 * kUs, 500 * kUs);
  std::uniform_int_distribution<int64_t> queueing_ns(100 * kUs, 2 * kMs);

  // Eight clock probes (the filter length) with symmetric random 0.05-0.5 ms delays; all but the
  // least-delayed one also queue 0.1-2 ms on the forward path only, which biases their theta by
  // half of that. Only the min-delay exchange gives theta within 1 us.
  constexpr int kClean = 3;
  constexpr int64_t kCleanDelayNs = 50 * kUs;
  int64_t t = 1 * kS;
  for (int i = 0; i < 8; ++i, t += 10 * kMs) {
    const int64_t d = i == kClean ? kCleanDelayNs : symmetric_ns(rng);
    const int64_t q = i == kClean ? 0 : queueing_ns(rng);
    sim.send(ProbeKind::clock, t, Path{d + q, d});
    sim.deliver_until(t + 5 * kMs);
  }
  DelayEstimate e = est.estimate(t);
  ASSERT_TRUE(e.offset_measured);
  EXPECT_FALSE(e.valid);  // no link probe yet
  EXPECT_NEAR(e.offset_s, 0.030, kOneUs);
  EXPECT_NEAR(e.offset_rtt_s, 2 * kCleanDelayNs * 1e-9, 1e-12);

  // Link probes: forward 50 ms, backward 0.1 ms, for 1 s at 100 Hz.
  sim.run_link(t, t + 1 * kS, 10 * kMs, [](int64_t) { return Path{50 * kMs, 100 * kUs}; });
  e = est.estimate(t + 1 * kS + 50 * kMs);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.forward.p50_s, 0.050, kOneUs);
  EXPECT_NEAR(e.backward.p50_s, 0.0001, kOneUs);
  EXPECT_NEAR(e.rtt.p50_s, 0.0501, 1e-12);
  EXPECT_NEAR(e.one_way_bound_s, 0.050, kOneUs);

  // Eight more noisy clock probes push the clean one out of the filter: theta_hat now comes from
  // a biased exchange (at least 50 us off), and offset_rtt shows it.
  t += 2 * kS;
  for (int i = 0; i < 8; ++i, t += 10 * kMs) {
    sim.send(ProbeKind::clock, t, Path{symmetric_ns(rng) + queueing_ns(rng), symmetric_ns(rng)});
    sim.deliver_until(t + 5 * kMs);
  }
  e = est.estimate(t);
  EXPECT_GT(std::abs(e.offset_s - 0.030), 40 * kOneUs);
  EXPECT_GT(e.offset_rtt_s, 2 * kCleanDelayNs * 1e-9);
}

}  // namespace
}  // namespace teleop::delay_estimator
