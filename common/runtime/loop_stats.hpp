#pragma once
#include <cstdint>
#include <vector>

namespace teleop::runtime {

/// Timing statistics of a periodic loop, allocation-free while recording.
///
/// Jitter is |measured period - nominal period|; wake-up latency is how late a tick woke after its
/// deadline (what cyclictest measures). Both are kept in histograms, the same at any run length:
/// exact 1 us bins below 1024 us, then 64 bins per octave (each 1/64 of its octave's start wide)
/// up to 100 ms, where larger values land. A percentile is the lower edge of its bin: exact to
/// 1 us below 1.024 ms, at most 1.6 % low above.
class LoopStats {
 public:
  /// @param nominal_period_ns  the loop's nominal period [ns], > 0
  explicit LoopStats(int64_t nominal_period_ns);

  /// Records one tick that woke at monotonic time `wake_ns` [ns], for the deadline `deadline_ns`
  /// (monotonic [ns]; negative: none, only the jitter is recorded).
  void record_wake(int64_t wake_ns, int64_t deadline_ns = -1);
  /// Counts one tick that ended after the next deadline, of which `skipped` whole deadlines passed
  /// and were not run.
  void record_overrun(int64_t skipped) {
    ++overruns_;
    skipped_ += skipped;
  }

  int64_t ticks() const { return ticks_; }
  /// Ticks that ended after the next deadline.
  int64_t overruns() const { return overruns_; }
  /// Deadlines skipped because whole periods passed during a late tick.
  int64_t skipped_deadlines() const { return skipped_; }
  /// Mean tick rate between the first and the last wake [Hz]; 0 before two ticks.
  double rate_hz() const;
  /// Percentile `p` in [0, 100] of |period - nominal| [us].
  double jitter_percentile_us(double p) const;
  double jitter_max_us() const { return static_cast<double>(max_jitter_ns_) / 1e3; }
  /// Percentile `p` in [0, 100] of the wake-up latency (wake - deadline) [us]; 0 before any.
  double wake_latency_percentile_us(double p) const;
  double wake_latency_max_us() const { return static_cast<double>(max_latency_ns_) / 1e3; }
  int64_t nominal_period_ns() const { return nominal_ns_; }

 private:
  int64_t nominal_ns_;
  int64_t ticks_ = 0;
  int64_t overruns_ = 0;
  int64_t skipped_ = 0;
  int64_t first_wake_ns_ = 0;
  int64_t last_wake_ns_ = 0;
  int64_t max_jitter_ns_ = 0;
  int64_t max_latency_ns_ = 0;
  std::vector<uint32_t> histogram_us_;
  std::vector<uint32_t> latency_us_;
};

}  // namespace teleop::runtime
