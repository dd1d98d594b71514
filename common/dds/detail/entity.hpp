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

/// Untyped reader with its own waitset for wait_for_data(). That waitset holds a guard condition
/// that the reader's DATA_AVAILABLE listener sets on Cyclone's receive thread (when no
/// on_data_available callback is installed), not a read condition: Cyclone signals a read
/// condition while it still holds the reader cache's lock, so the woken thread's take blocked on
/// that lock (one more sleep and wake-up per sample); the listener runs after the lock is released,
/// where ddsperf's waitset on the reader's DATA_AVAILABLE status is signalled too. The read
/// condition stays, unattached, for wait_for_data()'s lock-free check "samples in the cache?".
class ReaderCore {
 public:
  ReaderCore(const Participant& participant, dds_entity_t topic, const std::string& topic_name,
             const QosProfile& profile);
  [[nodiscard]] dds_entity_t handle() const noexcept { return reader_.get(); }
  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  /// Takes up to n <= kMaxTakeBatch samples into buffers[0..n); fills valid[i] and meta[i].
  /// Returns the number taken (0 if the cache is empty).
  std::size_t take_batch(void** buffers, bool* valid, SampleMeta* meta, std::size_t n);
  /// Blocks until the cache holds a sample (true) or `timeout_ns` passes (false); see the class comment.
  bool wait_for_data(int64_t timeout_ns);
  [[nodiscard]] int matched_writers() const;
  bool wait_for_writers(int min_count, int64_t timeout_ns) const;
  /// What the matched writer `writer_handle` (SampleMeta::writer_handle) announces: its USER_DATA
  /// and its participant's host, process name and pid (Cyclone's participant properties). Empty
  /// fields if it is no longer matched. Allocates: called once per writer (WriterFilter).
  [[nodiscard]] WriterAnnouncement describe_writer(uint64_t writer_handle) const;
  /// Function of a data listener: called with `context` on Cyclone's thread that delivered data.
  using DataCallback = void (*)(void* context);
  /// Makes `callback(context)` what the reader's DATA_AVAILABLE listener does (instead of waking
  /// wait_for_data()), or restores the wake-up when `callback` is null; returns once a running call
  /// of the previous one has returned.
  void set_data_listener(DataCallback callback, void* context);

 private:
  struct DataListener {
    DataCallback callback;  // null: wake wait_for_data() through `data_guard`
    void* context;
    dds_entity_t data_guard;
  };
  /// Installs `target` as the reader's DATA_AVAILABLE listener (replacing the previous one).
  void install_listener(std::unique_ptr<DataListener> target);
  /// Whether the reader cache holds a sample (the read condition's state; takes no cache lock).
  [[nodiscard]] bool cache_has_data() const;
  std::string topic_name_;
  dds_entity_t participant_;  // for the DCPSParticipant reader describe_writer makes on first use
  mutable Handle participants_reader_;
  std::unique_ptr<DataListener> listener_;  // Cyclone's listener argument: a stable address across moves
  Handle data_guard_;  // deleted after the reader: no listener call can set it afterwards
  Handle reader_;
  Handle read_condition_;
  Handle waitset_;  // declared last: detached and deleted first
};

}  // namespace detail
}  // namespace teleop::dds
