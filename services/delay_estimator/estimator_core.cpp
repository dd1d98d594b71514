#include "delay_estimator/estimator_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::delay_estimator {
namespace {

constexpr double kMaxDurationS = 1e6;  // keeps durations well inside int64 ns

[[noreturn]] void invalid(const std::string& field, const std::string& problem, const std::string& value) {
  throw std::invalid_argument("EstimatorSettings." + field + ": " + problem + " (got " + value + ")");
}

void check_duration(const char* field, double seconds) {
  if (!(std::isfinite(seconds) && seconds > 0 && seconds <= kMaxDurationS)) {
    invalid(field, "must be finite, > 0 and <= 1e6 s", std::to_string(seconds));
  }
}

void check_count(const char* field, std::size_t n) {
  if (n < 1) invalid(field, "must be >= 1", std::to_string(n));
}

int64_t to_ns(double seconds) { return std::llround(seconds * 1e9); }
double to_s(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// Nearest-rank percentile `percent` in [1, 100] of the sorted, non-empty `sorted[0, n)`: the value at
/// rank ceil(percent / 100 * n), computed in integers so that e.g. p99 of 100 samples is rank 99.
int64_t nearest_rank(const int64_t* sorted, std::size_t n, std::size_t percent) {
  const std::size_t rank = (percent * n + 99) / 100;
  return sorted[std::clamp<std::size_t>(rank, 1, n) - 1];
}

}  // namespace

void EstimatorSettings::validate() const {
  check_duration("window_s", window_s);
  check_count("max_window_samples", max_window_samples);
  check_count("clock_filter_size", clock_filter_size);
  check_duration("probe_timeout_s", probe_timeout_s);
  check_count("max_outstanding", max_outstanding);
}

const char* to_string(ReplyVerdict v) {
  switch (v) {
    case ReplyVerdict::accepted: return "accepted";
    case ReplyVerdict::unknown_sequence: return "unknown_sequence";
    case ReplyVerdict::non_causal: return "non_causal";
    case ReplyVerdict::mismatched_t1: return "mismatched_t1";
  }
  return "?";
}

LinkDelayEstimator::LinkDelayEstimator(EstimatorSettings settings) : settings_(settings) {
  settings_.validate();
  window_ns_ = to_ns(settings_.window_s);
  timeout_ns_ = to_ns(settings_.probe_timeout_s);
  probes_.resize(settings_.max_outstanding);
  window_.resize(settings_.max_window_samples);
  clock_filter_.resize(settings_.clock_filter_size);
  scratch_.resize(settings_.max_window_samples);
}

uint64_t LinkDelayEstimator::make_probe(ProbeKind kind, int64_t t1_ns) {
  // A full range would make the new sequence share the oldest awaited probe's slot: give that one up.
  if (next_sequence_ - oldest_awaited_ == probes_.size()) {
    count_lost(slot(oldest_awaited_));
    forget_answered_front();
  }
  const uint64_t sequence = next_sequence_++;
  slot(sequence) = Probe{sequence, t1_ns, kind, true};
  ++outstanding_count_;
  ++sent_;
  return sequence;
}

ReplyVerdict LinkDelayEstimator::on_reply(uint64_t sequence, int64_t t1_ns, int64_t t2_ns, int64_t t3_ns,
                                          int64_t t4_ns) {
  const bool in_range = sequence >= oldest_awaited_ && sequence < next_sequence_;
  Probe* probe = in_range ? &slot(sequence) : nullptr;
  ReplyVerdict verdict = ReplyVerdict::accepted;
  if (probe == nullptr || !probe->awaited || probe->sequence != sequence) {
    verdict = ReplyVerdict::unknown_sequence;
  } else if (t1_ns != probe->t1_ns) {
    verdict = ReplyVerdict::mismatched_t1;
  } else if (t4_ns < t1_ns || t3_ns < t2_ns || (t4_ns - t1_ns) < (t3_ns - t2_ns)) {
    verdict = ReplyVerdict::non_causal;
  }
  if (verdict != ReplyVerdict::accepted) {
    ++rejected_;
    return verdict;
  }

  const int64_t outbound_ns = t2_ns - t1_ns;
  const int64_t inbound_ns = t4_ns - t3_ns;
  const int64_t rtt_ns = outbound_ns + inbound_ns;  // == (t4 - t1) - (t3 - t2)
  if (probe->kind == ProbeKind::clock) {
    // theta = ((t2 - t1) + (t3 - t4)) / 2, truncated toward zero (< 1 ns).
    clock_filter_[clock_next_] = ClockSample{(outbound_ns - inbound_ns) / 2, rtt_ns};
    clock_next_ = (clock_next_ + 1) % clock_filter_.size();
    clock_size_ = std::min(clock_size_ + 1, clock_filter_.size());
    update_offset();
  } else {
    const std::size_t capacity = window_.size();
    if (window_size_ == capacity) {  // full: the oldest sample makes room
      window_head_ = (window_head_ + 1) % capacity;
      --window_size_;
    }
    window_[(window_head_ + window_size_) % capacity] = LinkSample{t4_ns, rtt_ns, outbound_ns, inbound_ns};
    ++window_size_;
  }
  probe->awaited = false;
  --outstanding_count_;
  ++received_;
  forget_answered_front();
  return verdict;
}

void LinkDelayEstimator::expire(int64_t now_ns) {
  // Scan the whole range rather than stop at the first young probe: t1 need not be monotonic.
  for (uint64_t s = oldest_awaited_; s < next_sequence_; ++s) {
    Probe& p = slot(s);
    if (p.awaited && now_ns - p.t1_ns > timeout_ns_) count_lost(p);
  }
  forget_answered_front();

  // Samples arrive in (nearly) t4 order; estimate() filters by t4 anyway, so popping from the
  // front only is enough to bound the work.
  const int64_t cutoff_ns = now_ns - window_ns_;
  while (window_size_ > 0 && window_[window_head_].t4_ns <= cutoff_ns) {
    window_head_ = (window_head_ + 1) % window_.size();
    --window_size_;
  }
}

DelayEstimate LinkDelayEstimator::estimate(int64_t now_ns) const {
  DelayEstimate e;
  const int64_t from_ns = now_ns - window_ns_;
  e.rtt = statistics(Quantity::rtt, from_ns, now_ns);
  e.valid = e.rtt.samples > 0;
  const bool one_way_known = offset_measured_ || settings_.assume_synchronized_clocks_until_measured;
  if (one_way_known) {
    e.forward = statistics(Quantity::forward, from_ns, now_ns);
    e.backward = statistics(Quantity::backward, from_ns, now_ns);
    e.one_way_bound_s = std::clamp(e.forward.max_s, 0.0, e.rtt.max_s);
  } else {
    e.one_way_bound_s = e.rtt.max_s;
  }
  e.offset_s = to_s(offset_ns_);
  e.offset_measured = offset_measured_;
  e.offset_rtt_s = to_s(offset_rtt_ns_);
  e.sent = sent_;
  e.received = received_;
  e.lost = lost_;
  e.rejected = rejected_;
  return e;
}

void LinkDelayEstimator::forget_answered_front() {
  while (oldest_awaited_ < next_sequence_ && !slot(oldest_awaited_).awaited) ++oldest_awaited_;
}

void LinkDelayEstimator::count_lost(Probe& p) {
  p.awaited = false;
  --outstanding_count_;
  ++lost_;
}

void LinkDelayEstimator::update_offset() {
  // Minimum-delay filter; on equal rtt the newer exchange wins (walk from oldest to newest).
  const std::size_t n = clock_filter_.size();
  const std::size_t oldest = (clock_next_ + n - clock_size_) % n;
  const ClockSample* best = nullptr;
  for (std::size_t i = 0; i < clock_size_; ++i) {
    const ClockSample& c = clock_filter_[(oldest + i) % n];
    if (best == nullptr || c.rtt_ns <= best->rtt_ns) best = &c;
  }
  offset_ns_ = best->theta_ns;
  offset_rtt_ns_ = best->rtt_ns;
  offset_measured_ = true;
}

DelayStatistics LinkDelayEstimator::statistics(Quantity q, int64_t from_exclusive_ns, int64_t to_inclusive_ns) const {
  // Gather in arrival order (for the jitter), then sort in place (for the percentiles).
  std::size_t n = 0;
  double sum_ns = 0, jitter_sum_ns = 0;  // double: no overflow whatever the samples
  for (std::size_t i = 0; i < window_size_; ++i) {
    const LinkSample& s = window_[(window_head_ + i) % window_.size()];
    if (s.t4_ns <= from_exclusive_ns || s.t4_ns > to_inclusive_ns) continue;
    const int64_t d = q == Quantity::rtt       ? s.rtt_ns
                      : q == Quantity::forward ? s.outbound_ns - offset_ns_
                                               : s.inbound_ns + offset_ns_;
    sum_ns += static_cast<double>(d);
    if (n > 0) jitter_sum_ns += std::abs(static_cast<double>(d) - static_cast<double>(scratch_[n - 1]));
    scratch_[n++] = d;
  }
  DelayStatistics st;
  st.samples = n;
  if (n == 0) return st;
  int64_t* begin = scratch_.data();
  std::sort(begin, begin + n);
  st.mean_s = sum_ns / static_cast<double>(n) * 1e-9;
  st.p50_s = to_s(nearest_rank(begin, n, 50));
  st.p99_s = to_s(nearest_rank(begin, n, 99));
  st.min_s = to_s(begin[0]);
  st.max_s = to_s(begin[n - 1]);
  st.jitter_s = n > 1 ? jitter_sum_ns / static_cast<double>(n - 1) * 1e-9 : 0.0;
  return st;
}

}  // namespace teleop::delay_estimator
