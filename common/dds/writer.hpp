#pragma once
/// Typed DDS data writer.
#include <chrono>
#include <cstdint>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"

namespace teleop::dds {

/// Typed data writer (RAII, move-only) in the participant's publisher (and so its partition).
/// Cyclone writes are thread-safe, so several threads may call write() on one Writer.
template <MessageType T>
class Writer {
 public:
  /// Creates a writer on `topic` with every policy of `profile`. Throws DdsError on failure.
  Writer(const Participant& participant, const Topic<T>& topic, const QosProfile& profile)
      : core_(participant, topic.handle(), topic.name(), profile) {}
  /// A writer for tools outside the run (the ROS 2 mode's mirrors): in the default partition "", where
  /// ROS 2 nodes are (they use no partitions), and not in the participant's per-topic tally, so
  /// lockstep neither reports nor waits for its samples.
  struct OutsideTheRun {};
  Writer(const Participant& participant, const Topic<T>& topic, const QosProfile& profile, OutsideTheRun)
      : core_(participant, topic.handle(), topic.name(), profile, false) {}

  /// Publishes one sample; the DDS source timestamp is the run clock now (core/run_clock.hpp: CLOCK_REALTIME on one host).
  /// Throws DdsError on failure (including a reliable write blocked longer than max_blocking_time).
  void write(const T& sample) { core_.write(&sample); }
  /// Publishes one sample with an explicit DDS source timestamp [ns since the Unix epoch], e.g. the
  /// sample's own source_time_ns so both clocks agree.
  void write(const T& sample, int64_t source_timestamp_ns) { core_.write(&sample, source_timestamp_ns); }
  /// Like write() but returns false instead of throwing when a reliable write times out.
  bool try_write(const T& sample) { return core_.try_write(&sample); }

  /// Number of currently matched readers (DDS publication-matched status, current_count).
  [[nodiscard]] int matched_readers() const { return core_.matched_readers(); }
  /// Blocks (on a waitset, no polling) until at least `min_count` readers are matched or `timeout`
  /// passes. Returns whether the count was reached.
  bool wait_for_readers(int min_count, std::chrono::nanoseconds timeout) const {
    return core_.wait_for_readers(min_count, timeout.count());
  }

  /// Blocks until every matched reliable reader acknowledged everything written so far, or `timeout`
  /// passes; true if acknowledged. Use before deleting a writer whose last samples must arrive
  /// (e.g. the launcher's stop command).
  bool wait_for_acks(std::chrono::nanoseconds timeout) const { return core_.wait_for_acks(timeout.count()); }

  [[nodiscard]] const std::string& topic_name() const noexcept { return core_.topic_name(); }
  [[nodiscard]] dds_entity_t handle() const noexcept { return core_.handle(); }

 private:
  detail::WriterCore core_;
};

}  // namespace teleop::dds
