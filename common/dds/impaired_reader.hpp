#pragma once
/// A Reader<T> with optional per-link latency injection (LinkImpairment), same take interface.
#include <time.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/run_clock.hpp"
#include "dds/delay_meter.hpp"
#include "dds/link_impairment.hpp"
#include "dds/reader.hpp"

namespace teleop::dds {

/// The run clock now [ns since the Unix epoch] (core/run_clock.hpp): the clock of DDS source time
/// stamps, CLOCK_REALTIME on one host.
inline int64_t realtime_now_ns() noexcept { return run_clock_now_ns(); }

/// Reader<T> + DelayLine: take_each() drains the DDS reader into the delay line and then hands out
/// the samples that are due (source time stamp + drawn delay <= now, CLOCK_REALTIME). Without an
/// impairment it is a pass-through (samples are handed out as they are taken, only counted).
/// SampleMeta.take_time_ns of a released sample is the time it was handed out, available_time_ns
/// its scheduled release time (source stamp + drawn delay: when the simulated network delivered it). Never allocates after
/// construction. One thread per reader.
///
/// Only the expected writer counts: with an `expected_writer` (the service the scenario says writes
/// the topic) and a participant with a writer identity, every sample first passes a WriterFilter
/// (dds/writer_filter.hpp): samples of any other writer (no identity, another run, another service)
/// and, for the control links' types, samples whose sequence number goes back are dropped before
/// they reach the delay line, the lockstep arrival count (on_arrival) or the caller, counted, and
/// each foreign writer is named once on stderr.
template <MessageType T>
class ImpairedReader {
 public:
  /// Samples in flight before the oldest is dropped (overflow): 4 s at 1 kHz.
  static constexpr std::size_t kDefaultCapacity = 4096;

  /// Throws DdsError (entity creation) or std::invalid_argument (bad impairment).
  /// `expected_writer`: the service whose writer feeds this reader ("" = any service of the
  /// participant's run; ignored when the participant has no writer identity: every writer counts).
  ImpairedReader(const Participant& participant, const Topic<T>& topic, const QosProfile& profile,
                 const std::optional<LinkImpairment>& impairment = std::nullopt,
                 const std::string& expected_writer = {}, std::size_t capacity = kDefaultCapacity)
      : reader_(participant, topic, history_for(profile, impairment.has_value(), participant.writer_identity().has_value())),
        filter_(expected(participant, expected_writer)),
        log_prefix_(participant.writer_identity() ? participant.writer_identity()->service + ": " : std::string()) {
    if (impairment) line_.emplace(*impairment, capacity);
  }

  /// History depth of an impaired reader's DDS cache, at least: the simulated network still
  /// delivers every sample when the reading process stalls (a depth-1 cache would keep only the
  /// newest). History is a reader-local policy: matching is unchanged.
  static constexpr int kImpairedHistoryDepth = 256;
  /// History depth of a filtered reader's DDS cache, at least: with depth 1, a foreign writer of the
  /// same instance (robot id) would overwrite the expected writer's newest sample in the cache
  /// before a tick takes it; the filter drops the foreign one only after the take.
  static constexpr int kFilteredHistoryDepth = 8;

  /// As Reader::take_each (fn(const T&, const SampleMeta&)), with the impairment applied at the
  /// current CLOCK_REALTIME. Returns the number of samples handed to fn.
  template <class F>
  std::size_t take_each(F&& fn) {
    if (!line_) return pass_through(fn);
    drain();
    return release(realtime_now_ns(), fn);
  }

  /// As take_each(fn) with an explicit release time `now_ns` [ns]: a lockstep tick's simulated time
  /// (the clock of the writers' source time stamps there), or a test's.
  template <class F>
  std::size_t take_each(int64_t now_ns, F&& fn) {
    if (!line_) return pass_through(fn);
    drain();
    return release(now_ns, fn);
  }

  /// Moves every sample waiting in the DDS cache into the delay line, handing none out; returns
  /// how many. Lockstep drains its inputs this way before a tick. Only with an impairment (a
  /// pass-through reader has no line to hold samples in).
  std::size_t drain() {
    if (!line_) throw std::logic_error("ImpairedReader::drain: '" + topic_name() + "' has no delay line");
    const int64_t now = realtime_now_ns();
    std::size_t admitted = 0;
    reader_.take_each([&](const T& sample, const SampleMeta& meta) {
      if (!admit(sample, meta)) return;
      ++admitted;
      if (on_arrival_) on_arrival_(sample);
      line_->offer(Item{sample, meta}, meta.source_timestamp_ns, now);
    });
    return admitted;
  }
  /// Calls `fn(const T&)` for every sample taken from DDS from now on, by drain() or take_each()
  /// (lockstep counts arrivals per writer this way). Set before the run; the call does not allocate.
  void on_arrival(std::function<void(const T&)> fn) { on_arrival_ = std::move(fn); }

  /// As Reader::take_latest over the released samples (newest source time stamp wins).
  bool take_latest(T& out, SampleMeta* meta = nullptr) {
    return detail::take_newest(*this, out, meta);
  }

  /// As Reader::on_data_available: `on_data()` runs on Cyclone's receive thread on each arrival
  /// (typically calling take_each()), instead of a thread waiting in wait_for_data(). With an
  /// impairment a delayed sample is released only by a later take_each, so this suits a pass-through
  /// reader (or a loop that also takes at its own times).
  void on_data_available(std::function<void()> on_data) { reader_.on_data_available(std::move(on_data)); }
  /// Removes the on_data_available() callback; returns once a running call has returned.
  void clear_data_available() { reader_.clear_data_available(); }

  /// Waits for data in the DDS reader cache (arrival, not release: a delayed sample may still be
  /// in flight in the delay line when this returns false).
  bool wait_for_data(std::chrono::nanoseconds timeout) { return reader_.wait_for_data(timeout); }
  [[nodiscard]] int matched_writers() const { return reader_.matched_writers(); }
  bool wait_for_writers(int min_count, std::chrono::nanoseconds timeout) const {
    return reader_.wait_for_writers(min_count, timeout);
  }
  [[nodiscard]] const std::string& topic_name() const noexcept { return reader_.topic_name(); }

  /// Whether an impairment is applied (false: pass-through).
  [[nodiscard]] bool impaired() const noexcept { return line_.has_value(); }
  /// The impairment, if any.
  [[nodiscard]] const LinkImpairment* impairment() const noexcept {
    return line_ ? &line_->impairment() : nullptr;
  }
  /// offered / dropped / released / overflow. In pass-through offered == released.
  [[nodiscard]] DelayLineCounters counters() const noexcept { return line_ ? line_->counters() : passthrough_; }
  /// Delay of every handed-out sample: release (or take) time minus its DDS source time stamp.
  [[nodiscard]] const DelayMeter& measured_delay() const noexcept { return *meter_; }
  /// Samples taken from DDS and not yet released.
  [[nodiscard]] std::size_t in_flight() const noexcept { return line_ ? line_->in_flight() : 0; }
  /// Who may feed this reader, and what it rejected: foreign writers and sequence regressions.
  [[nodiscard]] const WriterFilter& writer_filter() const noexcept { return filter_; }
  Reader<T>& reader() noexcept { return reader_; }
  const Reader<T>& reader() const noexcept { return reader_; }

 private:
  struct Item {
    T sample;
    SampleMeta meta;
  };

  static ExpectedWriter expected(const Participant& participant, const std::string& service) {
    const auto& identity = participant.writer_identity();
    return ExpectedWriter{identity ? identity->run : std::string(), service, kIncreasingSequence<T>};
  }

  /// Whether `sample` comes from a writer that may feed this reader, in sequence.
  bool admit(const T& sample, const SampleMeta& meta) {
    uint64_t sequence = 0;
    if constexpr (kIncreasingSequence<T>) sequence = sample.sequence_number;
    const auto verdict = filter_.admit(
        meta.writer_handle, sequence, [&](uint64_t writer) { return reader_.describe_writer(writer); },
        [&](const ForeignWriter& w) { std::cerr << log_prefix_ << describe_foreign_writer(topic_name(), w) << std::endl; });
    return verdict == WriterFilter::Verdict::accepted;
  }

  template <class F>
  std::size_t pass_through(F& fn) {
    std::size_t n = 0;
    reader_.take_each([&](const T& sample, const SampleMeta& meta) {
      if (!admit(sample, meta)) return;
      ++n;
      if (on_arrival_) on_arrival_(sample);
      meter_->record(meta.take_time_ns - meta.source_timestamp_ns);
      fn(sample, meta);
    });
    passthrough_.offered += n;
    passthrough_.released += n;
    return n;
  }

  template <class F>
  std::size_t release(int64_t now_ns, F& fn) {
    return line_->release_due(now_ns, [&](const Item& item, int64_t, int64_t release_ns) {
      SampleMeta m = item.meta;
      m.take_time_ns = now_ns;
      m.available_time_ns = release_ns;
      m.injected_delay_ns = release_ns - m.source_timestamp_ns;
      meter_->record(now_ns - m.source_timestamp_ns);
      fn(std::as_const(item.sample), std::as_const(m));
    });
  }

  static QosProfile history_for(QosProfile profile, bool impaired, bool filtered) {
    if (impaired) profile.history_depth = std::max(profile.history_depth, kImpairedHistoryDepth);
    if (filtered) profile.history_depth = std::max(profile.history_depth, kFilteredHistoryDepth);
    return profile;
  }

  Reader<T> reader_;
  WriterFilter filter_;
  std::string log_prefix_;  // "<service>: " for the foreign-writer lines
  std::optional<DelayLine<Item>> line_;
  DelayLineCounters passthrough_;
  std::function<void(const T&)> on_arrival_;
  std::unique_ptr<DelayMeter> meter_ = std::make_unique<DelayMeter>();  // 80 kB: off the stack
};

}  // namespace teleop::dds
