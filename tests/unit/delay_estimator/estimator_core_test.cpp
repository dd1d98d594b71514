// LinkDelayEstimator: NTP exchange arithmetic against hand-computed values, the min-delay clock
// filter, windowed statistics (constant, step, outlier, uniform jitter), losses, rejected replies,
// storage bounds, settings validation and allocation-free operation. Synthetic time stamps only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_estimator/estimator_core.hpp"

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::delay_estimator {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kUs = 1'000;
constexpr int64_t kS = 1'000'000'000;
constexpr double kOneUs = 1e-6;

/// Delays of one exchange [ns]: estimator -> responder and back.
struct Path {
  int64_t forward_ns = 0;
  int64_t backward_ns = 0;
};

/// A responder whose clock reads estimator time + offset, answering after a fixed turnaround, and
/// an event queue that delivers replies to the estimator in arrival (t4) order.
class Simulation {
 public:
  using OnArrival = std::function<void(ProbeKind kind, int64_t t4_ns)>;

  Simulation(LinkDelayEstimator& estimator, int64_t responder_offset_ns)
      : estimator_(estimator), offset_ns_(responder_offset_ns) {}

  /// Sends a probe at t1 over `path`; its reply is queued for t4.
  uint64_t send(ProbeKind kind, int64_t t1_ns, Path path) {
    const uint64_t seq = estimator_.make_probe(kind, t1_ns);
    Reply r;
    r.kind = kind;
    r.sequence = seq;
    r.t1 = t1_ns;
    r.t2 = t1_ns + path.forward_ns + offset_ns_;
    r.t3 = r.t2 + kTurnaroundNs;
    r.t4 = r.t3 - offset_ns_ + path.backward_ns;
    queue_.push(r);
    return seq;
  }

  /// Delivers every reply with t4 <= until_ns: on_reply, expire(t4), then `on_arrival`.
  void deliver_until(int64_t until_ns, const OnArrival& on_arrival = {}) {
    while (!queue_.empty() && queue_.top().t4 <= until_ns) {
      const Reply r = queue_.top();
      queue_.pop();
      EXPECT_EQ(estimator_.on_reply(r.sequence, r.t1, r.t2, r.t3, r.t4), ReplyVerdict::accepted);
      estimator_.expire(r.t4);
      if (on_arrival) on_arrival(r.kind, r.t4);
    }
  }

  /// Link probes every `period_ns` from `start_ns` to `end_ns` (exclusive) over `path_of(t1)`,
  /// delivering replies in between and all remaining ones at the end.
  void run_link(int64_t start_ns, int64_t end_ns, int64_t period_ns, const std::function<Path(int64_t)>& path_of,
                const OnArrival& on_arrival = {}) {
    for (int64_t t1 = start_ns; t1 < end_ns; t1 += period_ns) {
      deliver_until(t1, on_arrival);
      send(ProbeKind::link, t1, path_of(t1));
    }
    deliver_until(INT64_MAX, on_arrival);
  }

  static constexpr int64_t kTurnaroundNs = 20 * kUs;

 private:
  struct Reply {
    ProbeKind kind;
    uint64_t sequence;
    int64_t t1, t2, t3, t4;
    bool operator>(const Reply& o) const { return t4 > o.t4; }
  };
  LinkDelayEstimator& estimator_;
  int64_t offset_ns_;
  std::priority_queue<Reply, std::vector<Reply>, std::greater<Reply>> queue_;
};

void expect_same_statistics(const DelayStatistics& a, const DelayStatistics& b) {
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.mean_s, b.mean_s);
  EXPECT_EQ(a.p50_s, b.p50_s);
  EXPECT_EQ(a.p99_s, b.p99_s);
  EXPECT_EQ(a.min_s, b.min_s);
  EXPECT_EQ(a.max_s, b.max_s);
  EXPECT_EQ(a.jitter_s, b.jitter_s);
}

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

TEST(LinkDelayEstimatorTest, UnansweredProbesAreCountedLostAfterTheTimeout) {
  EstimatorSettings s;
  s.probe_timeout_s = 2.0;
  LinkDelayEstimator est{s};
  const uint64_t a = est.make_probe(ProbeKind::link, 0);
  const uint64_t b = est.make_probe(ProbeKind::clock, 10 * kMs);
  const uint64_t c = est.make_probe(ProbeKind::link, 20 * kMs);
  ASSERT_EQ(est.on_reply(b, 10 * kMs, 11 * kMs, 11 * kMs, 12 * kMs), ReplyVerdict::accepted);
  EXPECT_EQ(est.outstanding(), 2u);

  est.expire(2 * kS);  // a is exactly 2 s old: not older than the timeout yet
  EXPECT_EQ(est.estimate(2 * kS).lost, 0);
  est.expire(2 * kS + 1);
  EXPECT_EQ(est.estimate(2 * kS + 1).lost, 1);
  EXPECT_EQ(est.outstanding(), 1u);
  est.expire(2 * kS + 20 * kMs + 1);
  DelayEstimate e = est.estimate(2 * kS + 20 * kMs + 1);
  EXPECT_EQ(e.lost, 2);
  EXPECT_EQ(e.sent, 3);
  EXPECT_EQ(e.received, 1);
  EXPECT_EQ(est.outstanding(), 0u);

  // A late reply to a probe already counted lost is rejected, not counted twice.
  EXPECT_EQ(est.on_reply(a, 0, 1 * kMs, 1 * kMs, 3 * kS), ReplyVerdict::unknown_sequence);
  EXPECT_EQ(est.on_reply(c, 20 * kMs, 21 * kMs, 21 * kMs, 3 * kS), ReplyVerdict::unknown_sequence);
  e = est.estimate(3 * kS);
  EXPECT_EQ(e.rejected, 2);
  EXPECT_EQ(e.received, 1);
  EXPECT_FALSE(e.valid);
}

TEST(LinkDelayEstimatorTest, BadRepliesAreRejectedCountedAndChangeNothing) {
  LinkDelayEstimator est{EstimatorSettings{}};
  // One good link exchange: forward 5 ms, backward 1 ms.
  const uint64_t good = est.make_probe(ProbeKind::link, 100 * kMs);
  ASSERT_EQ(est.on_reply(good, 100 * kMs, 105 * kMs, 105 * kMs, 106 * kMs), ReplyVerdict::accepted);
  const int64_t t1 = 110 * kMs;
  const uint64_t pending = est.make_probe(ProbeKind::link, t1);
  const DelayEstimate reference = est.estimate(200 * kMs);

  struct Case {
    const char* what;
    uint64_t sequence;
    int64_t t1, t2, t3, t4;
    ReplyVerdict verdict;
  };
  const Case cases[] = {
      {"sequence 0 never sent", 0, t1, t1 + kMs, t1 + kMs, t1 + 2 * kMs, ReplyVerdict::unknown_sequence},
      {"sequence beyond the newest", pending + 1, t1, t1 + kMs, t1 + kMs, t1 + 2 * kMs,
       ReplyVerdict::unknown_sequence},
      {"duplicate of an answered probe", good, 100 * kMs, 105 * kMs, 105 * kMs, 106 * kMs,
       ReplyVerdict::unknown_sequence},
      {"t4 before t1", pending, t1, t1 + kMs, t1 + kMs, t1 - 1, ReplyVerdict::non_causal},
      {"t3 before t2", pending, t1, t1 + 2 * kMs, t1 + kMs, t1 + 3 * kMs, ReplyVerdict::non_causal},
      {"responder time longer than the round trip", pending, t1, t1 + kMs, t1 + 5 * kMs, t1 + 2 * kMs,
       ReplyVerdict::non_causal},
      {"echoed t1 differs", pending, t1 + 1, t1 + kMs, t1 + kMs, t1 + 2 * kMs, ReplyVerdict::mismatched_t1},
  };
  int64_t rejected = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    EXPECT_EQ(est.on_reply(c.sequence, c.t1, c.t2, c.t3, c.t4), c.verdict);
    ++rejected;
    const DelayEstimate e = est.estimate(200 * kMs);
    EXPECT_EQ(e.rejected, rejected);
    EXPECT_EQ(e.received, reference.received);
    EXPECT_EQ(e.offset_measured, reference.offset_measured);
    expect_same_statistics(e.rtt, reference.rtt);
    expect_same_statistics(e.forward, reference.forward);
    expect_same_statistics(e.backward, reference.backward);
    EXPECT_EQ(est.outstanding(), 1u);  // the pending probe is still awaited
  }

  // The rejected replies did not consume the pending probe: its real reply is accepted, once.
  EXPECT_EQ(est.on_reply(pending, t1, t1 + 7 * kMs, t1 + 7 * kMs, t1 + 8 * kMs), ReplyVerdict::accepted);
  EXPECT_EQ(est.on_reply(pending, t1, t1 + 7 * kMs, t1 + 7 * kMs, t1 + 8 * kMs), ReplyVerdict::unknown_sequence);
  const DelayEstimate e = est.estimate(200 * kMs);
  EXPECT_EQ(e.forward.samples, 2u);
  EXPECT_NEAR(e.forward.max_s, 0.007, 1e-12);
  EXPECT_EQ(e.rejected, rejected + 1);
}

TEST(LinkDelayEstimatorTest, WindowStorageKeepsTheNewestSamples) {
  EstimatorSettings s;
  s.window_s = 100.0;
  s.max_window_samples = 10;
  LinkDelayEstimator est{s};
  // 30 exchanges with forward delay 1, 2, ..., 30 ms: only the last 10 (21..30 ms) fit.
  int64_t t = 1 * kS;
  for (int64_t i = 1; i <= 30; ++i, t += 100 * kMs) {
    const uint64_t seq = est.make_probe(ProbeKind::link, t);
    ASSERT_EQ(est.on_reply(seq, t, t + i * kMs, t + i * kMs, t + i * kMs + 1 * kMs), ReplyVerdict::accepted);
  }
  const DelayEstimate e = est.estimate(t);
  EXPECT_EQ(e.forward.samples, 10u);
  EXPECT_NEAR(e.forward.min_s, 0.021, 1e-12);
  EXPECT_NEAR(e.forward.max_s, 0.030, 1e-12);
  EXPECT_NEAR(e.forward.jitter_s, 0.001, 1e-12);  // consecutive samples differ by 1 ms
  EXPECT_EQ(e.received, 30);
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

TEST(LinkDelayEstimatorTest, FullOutstandingTableCountsTheOldestProbeLost) {
  EstimatorSettings s;
  s.max_outstanding = 4;
  LinkDelayEstimator est{s};
  std::vector<uint64_t> seq;
  for (int i = 0; i < 6; ++i) seq.push_back(est.make_probe(ProbeKind::link, i * kMs));
  EXPECT_EQ(est.outstanding(), 4u);
  DelayEstimate e = est.estimate(10 * kMs);
  EXPECT_EQ(e.sent, 6);
  EXPECT_EQ(e.lost, 2);
  // Probes 1 and 2 were given up; 3..6 are still awaited.
  EXPECT_EQ(est.on_reply(seq[0], 0, kMs, kMs, 10 * kMs), ReplyVerdict::unknown_sequence);
  EXPECT_EQ(est.on_reply(seq[1], kMs, 2 * kMs, 2 * kMs, 10 * kMs), ReplyVerdict::unknown_sequence);
  EXPECT_EQ(est.on_reply(seq[2], 2 * kMs, 3 * kMs, 3 * kMs, 10 * kMs), ReplyVerdict::accepted);
  EXPECT_EQ(est.on_reply(seq[5], 5 * kMs, 6 * kMs, 6 * kMs, 10 * kMs), ReplyVerdict::accepted);
  e = est.estimate(10 * kMs);
  EXPECT_EQ(e.received, 2);
  EXPECT_EQ(e.rejected, 2);
  EXPECT_EQ(est.outstanding(), 2u);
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

TEST(LinkDelayEstimatorTest, HotPathDoesNotAllocate) {
  EstimatorSettings s;
  s.max_outstanding = 8;
  s.max_window_samples = 16;
  LinkDelayEstimator est{s};
  int valid_estimates = 0;
  const long before = operator_new_calls();
  int64_t t = 1 * kS;
  for (int i = 0; i < 200; ++i, t += 10 * kMs) {
    const ProbeKind kind = i % 4 == 0 ? ProbeKind::clock : ProbeKind::link;
    const uint64_t seq = est.make_probe(kind, t);
    if (i % 7 != 0) {  // some are never answered: evicted or timed out
      (void)est.on_reply(seq, t, t + 3 * kMs, t + 3 * kMs, t + 4 * kMs);
    }
    (void)est.on_reply(seq + 100, t, t, t, t);  // rejected
    est.expire(t + 4 * kMs);
    if (est.estimate(t + 4 * kMs).valid) ++valid_estimates;
  }
  const long after = operator_new_calls();  // before any gtest macro, which may allocate
  EXPECT_EQ(after, before);
  EXPECT_GT(valid_estimates, 150);
  EXPECT_GT(est.estimate(t).lost, 0);
}

TEST(EstimatorSettingsTest, ValidationNamesTheFieldAndTheValue) {
  EXPECT_NO_THROW(EstimatorSettings{}.validate());
  struct Case {
    const char* field;
    std::function<void(EstimatorSettings&)> spoil;
    const char* value;
  };
  const Case cases[] = {
      {"window_s", [](EstimatorSettings& s) { s.window_s = -0.5; }, "-0.5"},
      {"window_s", [](EstimatorSettings& s) { s.window_s = std::nan(""); }, "nan"},
      {"max_window_samples", [](EstimatorSettings& s) { s.max_window_samples = 0; }, "0"},
      {"clock_filter_size", [](EstimatorSettings& s) { s.clock_filter_size = 0; }, "0"},
      {"probe_timeout_s", [](EstimatorSettings& s) { s.probe_timeout_s = 0; }, "0"},
      {"probe_timeout_s", [](EstimatorSettings& s) { s.probe_timeout_s = 1e7; }, "10000000"},
      {"max_outstanding", [](EstimatorSettings& s) { s.max_outstanding = 0; }, "0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    EstimatorSettings s;
    c.spoil(s);
    try {
      LinkDelayEstimator est{s};
      ADD_FAILURE() << "constructor accepted a bad " << c.field;
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string("EstimatorSettings.") + c.field), std::string::npos) << message;
      EXPECT_NE(message.find(c.value), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace teleop::delay_estimator
