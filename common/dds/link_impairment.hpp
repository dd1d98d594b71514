#pragma once
/// Per-link latency injection: a DDS-free delay line (fault injection for a channel).
///
/// Like Drake's DiscreteTimeDelay, a channel delay is state (the samples in flight) plus an update
/// (release_due at the current time). Each offered sample gets its own delay
/// d = max(0, delay_s + jitter) and is released at source_time + d: the delay is counted from the
/// writer's source time stamp, so the real transport delay is part of it (a sample that arrives
/// later than source_time + d is released at once). Semantics: docs/topics.md, "Latency injection".
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/enum_names.hpp"

namespace teleop::dds {

/// Impairment of one link. Units: seconds, probability in [0, 1].
struct LinkImpairment {
  /// Constant part of the added delay [s], >= 0.
  double delay_s = 0;
  enum class Jitter { none, uniform, normal };
  /// Distribution of the per-sample delay variation.
  Jitter jitter = Jitter::none;
  /// uniform: half-width [s] (delay_s + U(-jitter_s, +jitter_s)); normal: standard deviation [s].
  /// The total delay is clipped at zero. >= 0.
  double jitter_s = 0;
  /// Probability that a sample is dropped [-], in [0, 1].
  double loss_probability = 0;
  /// Seed of the link's std::mt19937_64: the same seed and the same offers give the same delays
  /// and losses.
  uint64_t seed = 1;
  /// If true a sample is never released before one offered earlier (its release time is
  /// max(own, previous release)); if false jitter may reorder samples.
  bool preserve_order = true;
  /// A change of the constant delay during the run: from `at_s` after the link's first sample
  /// (its source time stamp) on, the constant part is `delay_s`. For experiments on how
  /// estimators and predictors follow a changing delay.
  struct DelayStep {
    double at_s = 0;     ///< [s] since the first sample offered to the line, >= 0, increasing
    double delay_s = 0;  ///< new constant delay [s], >= 0
  };
  std::vector<DelayStep> delay_steps{};

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
  /// True if the impairment changes nothing (no delay, no jitter, no loss).
  [[nodiscard]] bool is_pass_through() const noexcept {
    return delay_s == 0 && (jitter == Jitter::none || jitter_s == 0) && loss_probability == 0 && delay_steps.empty();
  }
  /// The smallest delay a sample can get [s]: the smallest constant part (delay_s or a step's)
  /// minus the jitter's reach (uniform: jitter_s; normal: unbounded), clipped at zero.
  [[nodiscard]] double min_delay_s() const noexcept {
    double d = delay_s;
    for (const auto& step : delay_steps) d = std::min(d, step.delay_s);
    if (jitter == Jitter::uniform) d -= jitter_s;
    if (jitter == Jitter::normal && jitter_s > 0) d = 0;
    return std::max(0.0, d);
  }
  /// The constant delay in force `since_first_s` after the first sample [s].
  [[nodiscard]] double delay_at(double since_first_s) const noexcept {
    double d = delay_s;
    for (const auto& step : delay_steps)
      if (since_first_s >= step.at_s) d = step.delay_s;
    return d;
  }
};

constexpr auto enum_names(LinkImpairment::Jitter) {
  using J = LinkImpairment::Jitter;
  return std::array{EnumName{J::none, "none"}, EnumName{J::uniform, "uniform"}, EnumName{J::normal, "normal"}};
}


/// Counters of one delay line.
struct DelayLineCounters {
  uint64_t offered = 0;   ///< samples passed to offer()
  uint64_t dropped = 0;   ///< dropped by loss_probability
  uint64_t released = 0;  ///< passed to release_due()'s callback
  uint64_t overflow = 0;  ///< dropped (oldest in flight) because the line was full
};

/// Draws per-sample delays and losses of a LinkImpairment (one random engine per link).
class ImpairmentSampler {
 public:
  /// Throws std::invalid_argument if `impairment` is invalid.
  explicit ImpairmentSampler(const LinkImpairment& impairment);
  /// Delay of the next sample [ns], >= 0. Always consumes the same number of draws per call for a
  /// given jitter kind, so loss and delay sequences are repeatable. `source_time_ns` (any clock,
  /// the same for every call) selects the delay step in force; the first call sets the origin.
  int64_t draw_delay_ns(int64_t source_time_ns = 0);
  /// Whether the next sample is lost.
  bool draw_loss();
  [[nodiscard]] const LinkImpairment& impairment() const noexcept { return imp_; }

 private:
  LinkImpairment imp_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool have_origin_ = false;
  int64_t origin_ns_ = 0;
};

/// Fixed-capacity delay line of samples of type T (copyable). Storage is allocated once in the
/// constructor; offer() and release_due() never allocate. Not thread-safe (one thread per line).
template <class T>
class DelayLine {
 public:
  /// `capacity` >= 1 samples in flight. Throws std::invalid_argument on a bad impairment/capacity.
  DelayLine(const LinkImpairment& impairment, std::size_t capacity)
      : sampler_(impairment), capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("DelayLine: capacity must be >= 1");
    heap_.reserve(capacity);
  }

  /// Offers one sample written at `source_time_ns` (any clock, the same as release_due's `now_ns`).
  /// Draws its delay and loss; schedules it at source_time_ns + delay (with preserve_order, no
  /// earlier than the previous sample's release). If the line is full the oldest sample in flight is
  /// dropped (counted as overflow). `now_ns` is the offer time; it is not used for the schedule (the
  /// delay counts from the source time) and is kept for symmetry with release_due.
  void offer(const T& sample, int64_t source_time_ns, int64_t now_ns) {
    (void)now_ns;
    ++counters_.offered;
    // Both draws for every sample: the delay sequence does not depend on which samples are lost.
    const bool lost = sampler_.draw_loss();
    const int64_t delay_ns = sampler_.draw_delay_ns(source_time_ns);
    if (lost) {
      ++counters_.dropped;
      return;
    }
    int64_t release = source_time_ns + delay_ns;
    if (sampler_.impairment().preserve_order) {
      if (have_last_ && release < last_release_ns_) release = last_release_ns_;
      last_release_ns_ = release;
      have_last_ = true;
    }
    if (heap_.size() == capacity_) drop_oldest();
    heap_.push_back(Entry{release, next_seq_++, source_time_ns, sample});
    std::push_heap(heap_.begin(), heap_.end(), later);
  }

  /// Calls `fn(const T& sample, int64_t source_time_ns, int64_t release_time_ns)` for every sample
  /// whose release time is <= now_ns, in release order (ties: offer order). Returns how many.
  template <class F>
  std::size_t release_due(int64_t now_ns, F&& fn) {
    std::size_t n = 0;
    while (!heap_.empty() && heap_.front().release_ns <= now_ns) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      const Entry& e = heap_.back();
      ++counters_.released;
      ++n;
      fn(static_cast<const T&>(e.sample), e.source_ns, e.release_ns);
      heap_.pop_back();
    }
    return n;
  }

  /// Release time of the next sample [ns], or false if the line is empty.
  bool next_release_ns(int64_t& out) const {
    if (heap_.empty()) return false;
    out = heap_.front().release_ns;
    return true;
  }

  [[nodiscard]] std::size_t in_flight() const noexcept { return heap_.size(); }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] const DelayLineCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const LinkImpairment& impairment() const noexcept { return sampler_.impairment(); }

 private:
  struct Entry {
    int64_t release_ns;
    uint64_t seq;  // offer order: breaks ties and identifies the oldest
    int64_t source_ns;
    T sample;
  };
  // Min-heap on (release time, offer order).
  static bool later(const Entry& a, const Entry& b) {
    return a.release_ns != b.release_ns ? a.release_ns > b.release_ns : a.seq > b.seq;
  }

  void drop_oldest() {
    // Rare path (the line is full): linear search of the earliest offered sample, then re-heapify.
    auto oldest = std::min_element(heap_.begin(), heap_.end(),
                                   [](const Entry& a, const Entry& b) { return a.seq < b.seq; });
    *oldest = heap_.back();
    heap_.pop_back();
    std::make_heap(heap_.begin(), heap_.end(), later);
    ++counters_.overflow;
  }

  ImpairmentSampler sampler_;
  std::size_t capacity_;
  std::vector<Entry> heap_;
  DelayLineCounters counters_;
  uint64_t next_seq_ = 0;
  int64_t last_release_ns_ = 0;
  bool have_last_ = false;
};

}  // namespace teleop::dds
