#pragma once
// Shared pieces of the delay estimator core tests: time units, a simulated responder with a reply
// queue in arrival order, and a field-by-field comparison of statistics.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "delay_estimator/estimator_core.hpp"

namespace teleop::delay_estimator::test {

inline constexpr int64_t kMs = 1'000'000;
inline constexpr int64_t kUs = 1'000;
inline constexpr int64_t kS = 1'000'000'000;
inline constexpr double kOneUs = 1e-6;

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

inline void expect_same_statistics(const DelayStatistics& a, const DelayStatistics& b) {
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.mean_s, b.mean_s);
  EXPECT_EQ(a.p50_s, b.p50_s);
  EXPECT_EQ(a.p99_s, b.p99_s);
  EXPECT_EQ(a.min_s, b.min_s);
  EXPECT_EQ(a.max_s, b.max_s);
  EXPECT_EQ(a.jitter_s, b.jitter_s);
}

}  // namespace teleop::delay_estimator::test
