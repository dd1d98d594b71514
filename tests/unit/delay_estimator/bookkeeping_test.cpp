// LinkDelayEstimator: losses, rejected replies, storage bounds and allocation-free operation.
// Synthetic time stamps only.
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

// Heap allocations of this test binary (tests/unit/common/alloc_counter.cpp replaces operator new).
long operator_new_calls();

namespace teleop::delay_estimator {
namespace {

using namespace teleop::delay_estimator::test;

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

}  // namespace
}  // namespace teleop::delay_estimator
