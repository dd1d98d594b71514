#pragma once
/// The delay estimator without DDS: NTP four-timestamp exchanges (RFC 5905) on one link.
///
/// A probe leaves the estimator at t1 (estimator clock), reaches the responder at t2 (responder
/// clock), the reply leaves at t3 (responder clock) and arrives back at t4 (estimator clock):
///   rtt      = (t4 - t1) - (t3 - t2)
///   theta    = ((t2 - t1) + (t3 - t4)) / 2      responder clock minus estimator clock
///   forward  = (t2 - t1) - theta_hat,  backward = (t4 - t3) + theta_hat
///
/// Two kinds of probes: link probes take the link's impaired path and give rtt, forward and
/// backward delay; clock probes take the raw symmetric network path and only estimate theta.
///
/// Why windowed quantiles and NTP's minimum-delay filter:
/// - A sliding time window adapts in bounded time: after a step in delay, p50 switches once half
///   the window holds new samples, i.e. within about window_s / 2 + the new delay (a step up is a
///   little faster: no sample arrives for the step's height after the last old one). An EWMA such as
///   RFC 6298's SRTT (alpha = 1/8) needs ~30 samples to come within 2 % of a step, and one outlier
///   moves it; a quantile ignores single outliers (they show in max and the bound, where they belong).
/// - Clock probes see queueing noise that is not symmetric per exchange; the exchange with the
///   smallest rtt among the last few was queued least, so its theta is the most accurate (RFC 5905
///   clock filter). Its rtt bounds that offset's error by +-rtt/2.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace teleop::delay_estimator {

struct EstimatorSettings {
  double window_s = 0.5;                  ///< sliding time window of link probes used for the statistics [s], > 0
  std::size_t max_window_samples = 1024;  ///< storage bound of the window (allocated once), >= 1
  std::size_t clock_filter_size = 8;      ///< NTP min-delay filter length [clock probes], >= 1
  double probe_timeout_s = 2.0;           ///< a probe with no reply after this is counted lost [s], > 0
  /// Bound on probes awaiting a reply (allocated once), >= 1. Precisely it bounds the span of
  /// sequence numbers from the oldest awaited probe to the newest, so that a reply is found by
  /// index; at 100 Hz the default spans 5.1 s, beyond probe_timeout_s, so it only bites on misuse.
  std::size_t max_outstanding = 512;
  /// Before any clock probe has been answered: if true take theta_hat = 0 (forward and backward are
  /// reported, offset_measured = false); if false report no forward/backward statistics until then.
  bool assume_synchronized_clocks_until_measured = true;

  /// Throws std::invalid_argument naming the offending field and its value. Durations must also be
  /// finite and at most 1e6 s, so that they fit int64 nanoseconds.
  void validate() const;
};

/// Statistics of one delay over the window [s]. All zero when samples == 0.
struct DelayStatistics {
  double mean_s = 0;
  double p50_s = 0;  ///< nearest-rank percentile on the window
  double p99_s = 0;  ///< nearest-rank percentile on the window
  double max_s = 0;
  double min_s = 0;
  /// Mean |d_i - d_{i-1}| over consecutive samples (in arrival order) of the window: RFC 3550
  /// interarrival jitter without its 1/16 smoothing. 0 with fewer than two samples.
  double jitter_s = 0;
  std::size_t samples = 0;
};

struct DelayEstimate {
  bool valid = false;                ///< at least one link probe in the window
  DelayStatistics rtt, forward, backward;
  double offset_s = 0;               ///< theta_hat, responder minus estimator clock [s]
  bool offset_measured = false;      ///< theta_hat comes from a clock probe (not the assumption 0)
  double offset_rtt_s = 0;           ///< rtt of the clock probe theta_hat came from [s]
  /// Upper bound of the forward one-way delay [s]: max of forward over the window, clipped to
  /// [0, max rtt of the window] (a one-way delay is never negative nor longer than the round
  /// trip); the max rtt alone while forward is not reported.
  double one_way_bound_s = 0;
  int64_t sent = 0;                  ///< probes made (link + clock)
  int64_t received = 0;              ///< accepted replies (link + clock)
  int64_t lost = 0;                  ///< probes timed out or evicted from the outstanding table
  int64_t rejected = 0;              ///< replies refused by on_reply
};

enum class ProbeKind { link, clock };

/// Outcome of on_reply.
enum class ReplyVerdict {
  accepted,
  unknown_sequence,  ///< never sent, already answered, or already counted lost
  non_causal,        ///< t4 < t1, t3 < t2 or rtt < 0
  mismatched_t1,     ///< the echoed t1 differs from the one sent
};

const char* to_string(ReplyVerdict v);

/// Delay statistics of one link from NTP exchanges. All storage is allocated in the constructor;
/// make_probe, on_reply, expire and estimate never allocate. Not thread-safe: estimate() sorts in a
/// mutable member scratch buffer, so even concurrent const calls are not allowed.
///
/// Time stamps are int64 ns of each side's clock; the two clocks may differ by any offset that
/// keeps differences of time stamps within int64 (about +-292 years).
class LinkDelayEstimator {
 public:
  /// Throws std::invalid_argument if `settings` is invalid.
  explicit LinkDelayEstimator(EstimatorSettings settings);

  /// Registers a probe sent at `t1_ns` (estimator clock) [ns]; returns its sequence number
  /// (1, 2, ...). If max_outstanding probes are already awaited, the oldest one is counted lost.
  uint64_t make_probe(ProbeKind kind, int64_t t1_ns);

  /// A reply to probe `sequence` with its four time stamps [ns] (t1 as echoed by the responder).
  /// Anything but `accepted` is counted as rejected and changes nothing else: the probe, if known,
  /// stays awaited.
  ReplyVerdict on_reply(uint64_t sequence, int64_t t1_ns, int64_t t2_ns, int64_t t3_ns, int64_t t4_ns);

  /// Counts probes sent more than probe_timeout_s before `now_ns` as lost and forgets them; drops
  /// link samples that arrived (t4) at or before now - window_s [ns, estimator clock].
  void expire(int64_t now_ns);

  /// Statistics over the link probes that arrived (t4) in (now - window_s, now] [ns, estimator
  /// clock]. Forward and backward use the current theta_hat for every sample of the window.
  DelayEstimate estimate(int64_t now_ns) const;

  /// Probes awaiting a reply.
  std::size_t outstanding() const { return outstanding_count_; }
  /// theta_hat [ns]: 0 until a clock probe has been answered.
  int64_t offset_ns() const { return offset_ns_; }
  bool offset_measured() const { return offset_measured_; }
  const EstimatorSettings& settings() const { return settings_; }

 private:
  struct Probe {
    uint64_t sequence = 0;
    int64_t t1_ns = 0;
    ProbeKind kind = ProbeKind::link;
    bool awaited = false;
  };
  struct LinkSample {
    int64_t t4_ns = 0;        // arrival, estimator clock
    int64_t rtt_ns = 0;
    int64_t outbound_ns = 0;  // t2 - t1: forward delay + theta
    int64_t inbound_ns = 0;   // t4 - t3: backward delay - theta
  };
  struct ClockSample {
    int64_t theta_ns = 0;
    int64_t rtt_ns = 0;
  };
  enum class Quantity { rtt, forward, backward };

  Probe& slot(uint64_t sequence) { return probes_[sequence % probes_.size()]; }
  void forget_answered_front();
  void count_lost(Probe& p);
  void update_offset();
  DelayStatistics statistics(Quantity q, int64_t from_exclusive_ns, int64_t to_inclusive_ns) const;

  EstimatorSettings settings_;
  int64_t window_ns_;
  int64_t timeout_ns_;

  // Outstanding probes: a ring indexed by sequence % capacity covering the sequence numbers
  // [oldest_awaited_, next_sequence_). Answered probes inside the range stay as tombstones until
  // the front passes them, so the span of that range (not only the awaited count) is bounded.
  std::vector<Probe> probes_;
  uint64_t next_sequence_ = 1;
  uint64_t oldest_awaited_ = 1;
  std::size_t outstanding_count_ = 0;

  // Link samples in arrival order: ring of capacity max_window_samples, the oldest overwritten.
  std::vector<LinkSample> window_;
  std::size_t window_head_ = 0;  // index of the oldest sample
  std::size_t window_size_ = 0;

  // Clock filter: the last clock_filter_size clock exchanges.
  std::vector<ClockSample> clock_filter_;
  std::size_t clock_next_ = 0;
  std::size_t clock_size_ = 0;
  int64_t offset_ns_ = 0;
  int64_t offset_rtt_ns_ = 0;
  bool offset_measured_ = false;

  int64_t sent_ = 0, received_ = 0, lost_ = 0, rejected_ = 0;

  mutable std::vector<int64_t> scratch_;  // estimate(): one quantity of the window, sorted in place
};

}  // namespace teleop::delay_estimator
