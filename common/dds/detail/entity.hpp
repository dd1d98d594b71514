#pragma once
// Implementation details of the typed wrappers: untyped cores whose bodies (src/entities.cpp) are
// the only code calling the Cyclone C API. Not for direct use by services.
#include <cstddef>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "dds/ddsc/dds_basic_types.h"  // dds_entity_t (plain typedef; no Cyclone API)
#include "dds/ddsc/dds_public_impl.h"  // dds_topic_descriptor_t (also included by generated "teleop.h")
#include "dds/ddsrt/retcode.h"         // dds_return_t
#include "dds/detail/data_signal.hpp"

namespace teleop::dds {

class Participant;
struct QosProfile;
struct WriterAnnouncement;

/// Per-sample metadata handed to Reader::take_each() callbacks.
struct SampleMeta {
  /// DDS source timestamp [ns since the Unix epoch, CLOCK_REALTIME of the writer]; set by the writer
  /// at write time (or explicitly with Writer::write(sample, source_timestamp_ns)).
  int64_t source_timestamp_ns = 0;
  /// When this process took the sample from the reader cache [ns since the Unix epoch]. Cyclone 0.10
  /// exposes no reception timestamp, so this is the closest substitute (it includes the time the
  /// sample waited in the reader cache).
  int64_t take_time_ns = 0;
  /// When the sample became available to the service [ns since the Unix epoch]: its scheduled
  /// release time behind an injected latency (ImpairedReader), otherwise the take time.
  int64_t available_time_ns = 0;
  /// The writer's DDS instance handle (dds_sample_info_t.publication_handle): one per writer, a new
  /// one when a service is restarted; ReaderCore::describe_writer tells who it is.
  uint64_t writer_handle = 0;
  /// The delay the framework itself injected on this sample [ns]: its scheduled release time minus
  /// its source time stamp behind a `latency:` block (the drawn delay, plus any wait to keep order),
  /// otherwise 0. A sample's age by its stamp leaves this out (docs/topics.md, "Stale inputs").
  int64_t injected_delay_ns = 0;
};

namespace detail {

/// Owns one Cyclone entity handle: deletes it on destruction (errors ignored: the parent may already
/// have deleted it), move-only.
class Handle {
 public:
  Handle() = default;
  explicit Handle(dds_entity_t h) noexcept : h_(h) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : h_(other.release()) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      h_ = other.release();
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  [[nodiscard]] dds_entity_t get() const noexcept { return h_; }
  dds_entity_t release() noexcept {
    const dds_entity_t h = h_;
    h_ = 0;
    return h;
  }
  void reset() noexcept;

 private:
  dds_entity_t h_ = 0;
};

/// Untyped topic creation.
dds_entity_t create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                          const std::string& name);

/// Largest batch one take call moves into caller-provided storage.
inline constexpr std::size_t kMaxTakeBatch = 16;

/// Untyped writer: everything but the sample type.
class WriterCore {
 public:
  /// `in_run`: in the participant's publisher (the run's partition), its writes counted in the
  /// participant's tally of the topic (lockstep's counts). Otherwise a writer for tools outside the
  /// run (a ROS 2 mirror): in the default partition, uncounted.
  WriterCore(const Participant& participant, dds_entity_t topic, const std::string& topic_name,
             const QosProfile& profile, bool in_run = true);
  [[nodiscard]] dds_entity_t handle() const noexcept { return writer_.get(); }
  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  void write(const void* sample);
  void write(const void* sample, int64_t source_timestamp_ns);
  /// false if a reliable write timed out (history full, reader not acknowledging); throws otherwise.
  bool try_write(const void* sample);
  [[nodiscard]] int matched_readers() const;
  bool wait_for_readers(int min_count, int64_t timeout_ns) const;
  bool wait_for_acks(int64_t timeout_ns) const;

 private:
  std::string topic_name_;
  Handle writer_;
  std::atomic<uint64_t>* written_ = nullptr;  // the participant's count of this topic (Participant::writes)
  std::unique_ptr<std::atomic<uint64_t>> uncounted_;  // where written_ points for an uncounted writer
};

/// Untyped reader. Its DataNotifier (the reader's DATA_AVAILABLE listener, run on Cyclone's receive
/// thread after the reader cache is released) raises the reader's own DataSignal, which
/// wait_for_data() waits for; a DataWaiter subscribes to the same notifier (data_signal.hpp).
class ReaderCore {
 public:
  ReaderCore(const Participant& participant, dds_entity_t topic, const std::string& topic_name,
             const QosProfile& profile);
  [[nodiscard]] dds_entity_t handle() const noexcept { return reader_.get(); }
  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  /// Takes up to n <= kMaxTakeBatch samples into buffers[0..n); fills valid[i] and meta[i].
  /// Returns the number taken (0 if the cache is empty).
  std::size_t take_batch(void** buffers, bool* valid, SampleMeta* meta, std::size_t n);
  /// Blocks until the cache holds a sample (true) or `timeout_ns` passes (false): Reader::wait_for_data.
  bool wait_for_data(int64_t timeout_ns);
  /// When the reader's DATA_AVAILABLE listener last ran [ns since the Unix epoch, run clock]; 0 before.
  [[nodiscard]] int64_t last_arrival_ns() const noexcept { return notifier_->last_arrival_ns(); }
  [[nodiscard]] int matched_writers() const;
  bool wait_for_writers(int min_count, int64_t timeout_ns) const;
  /// What the matched writer `writer_handle` (SampleMeta::writer_handle) announces: its USER_DATA
  /// and its participant's host, process name and pid (Cyclone's participant properties). Empty
  /// fields if it is no longer matched. Allocates: called once per writer (WriterFilter).
  [[nodiscard]] WriterAnnouncement describe_writer(uint64_t writer_handle) const;
  /// Function of a data listener: called with `context` on Cyclone's thread that delivered data.
  using DataCallback = DataNotifier::Callback;
  /// Makes `callback(context)` what an arrival does (instead of waking wait_for_data()), or
  /// restores the wake-up when `callback` is null; returns once a running call of the previous one
  /// has returned. Not from within the callback.
  void set_data_listener(DataCallback callback, void* context) { notifier_->set_callback(callback, context); }

 private:
  std::string topic_name_;
  dds_entity_t participant_;  // for the DCPSParticipant reader describe_writer makes on first use
  mutable Handle participants_reader_;
  std::unique_ptr<DataSignal> signal_;  // heap: a stable address across moves; outlives notifier_
  Handle reader_;
  std::unique_ptr<DataNotifier> notifier_;  // declared last: removes its listener before the reader goes
};

}  // namespace detail
}  // namespace teleop::dds
