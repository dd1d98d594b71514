#pragma once
/// Typed DDS data reader.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer_filter.hpp"

namespace teleop::dds {

namespace detail {
/// The newest (by source time stamp; the later-taken on ties) of the samples `reader.take_each`
/// hands out, into `out` (and its metadata into `*meta` if non-null). False if there was none.
template <class R, class T>
bool take_newest(R& reader, T& out, SampleMeta* meta) {
  bool found = false;
  int64_t newest = 0;
  reader.take_each([&](const T& sample, const SampleMeta& m) {
    if (!found || m.source_timestamp_ns >= newest) {
      out = sample;
      newest = m.source_timestamp_ns;
      if (meta != nullptr) *meta = m;
      found = true;
    }
  });
  return found;
}
}  // namespace detail

/// Typed data reader (RAII, move-only) in the participant's subscriber (and so its partition), with
/// its own wake-up signal for wait_for_data(). Samples are fixed-size PODs taken into stack storage in
/// batches of detail::kMaxTakeBatch: take_latest() and take_each() never allocate.
/// One thread per Reader (the waitset is not shared).
template <MessageType T>
class Reader {
 public:
  /// Creates a reader on `topic` with every policy of `profile`. Throws DdsError on failure.
  Reader(const Participant& participant, const Topic<T>& topic, const QosProfile& profile)
      : core_(participant, topic.handle(), topic.name(), profile) {}

  /// Takes every available sample and calls `fn(const T& sample, const SampleMeta& meta)` for each
  /// valid one (dispose/unregister notifications are skipped), in cache order (per instance, oldest
  /// first). Returns the number of valid samples.
  template <class F>
  std::size_t take_each(F&& fn) {
    constexpr std::size_t kBatch = detail::kMaxTakeBatch;
    std::array<T, kBatch> samples;  // uninitialised is fine: Cyclone overwrites each taken slot
    std::array<void*, kBatch> buffers;
    std::array<bool, kBatch> valid;
    std::array<SampleMeta, kBatch> meta;
    for (std::size_t i = 0; i < kBatch; ++i) buffers[i] = &samples[i];
    std::size_t count = 0;
    for (;;) {
      const std::size_t n = core_.take_batch(buffers.data(), valid.data(), meta.data(), kBatch);
      for (std::size_t i = 0; i < n; ++i) {
        if (!valid[i]) continue;
        ++count;
        fn(std::as_const(samples[i]), std::as_const(meta[i]));
      }
      if (n < kBatch) return count;
    }
  }

  /// Takes every available sample and stores the newest valid one (largest DDS source timestamp;
  /// the later-taken one on ties) in `out`. Returns false and leaves `out` untouched if there was
  /// none.
  bool take_latest(T& out) { return take_latest(out, nullptr); }
  /// As take_latest(T&), also reporting the chosen sample's metadata in `*meta` when non-null.
  bool take_latest(T& out, SampleMeta* meta) {
    return detail::take_newest(*this, out, meta);
  }

  /// Blocks (no polling) until a sample is in the reader cache or `timeout` passes. Returns true
  /// immediately if samples are already waiting; false on timeout. A zero timeout polls; about
  /// nanoseconds::max() waits forever. The wake-up comes from the reader's DATA_AVAILABLE listener on
  /// Cyclone's receive thread once it has released the cache, through a signal it raises without
  /// holding a lock the woken thread needs (detail::DataSignal); not while an on_data_available()
  /// callback is installed. Does not allocate.
  bool wait_for_data(std::chrono::nanoseconds timeout) { return core_.wait_for_data(timeout.count()); }
  /// When the reader's DATA_AVAILABLE listener last ran [ns since the Unix epoch, run clock]: the
  /// latest arrival's time (Cyclone 0.10 has no reception time stamp); 0 before the first.
  [[nodiscard]] int64_t last_arrival_ns() const noexcept { return core_.last_arrival_ns(); }

  /// Calls `on_data()` on Cyclone's receive thread each time samples arrive (DATA_AVAILABLE
  /// listener), instead of a thread waking from wait_for_data(): the lowest latency from arrival to
  /// handling, one thread wake-up less per hop. `on_data` typically calls take_each(); it then owns
  /// the reader (no other thread may take), must not block, and delays the delivery of every other
  /// sample of the participant while it runs. Replaces a previous one. Throws DdsError on failure.
  void on_data_available(std::function<void()> on_data) {
    auto fn = std::make_unique<std::function<void()>>(std::move(on_data));
    core_.set_data_listener([](void* f) { (*static_cast<std::function<void()>*>(f))(); }, fn.get());
    on_data_ = std::move(fn);
  }
  /// Removes the on_data_available() callback; returns once a running call has returned.
  void clear_data_available() {
    core_.set_data_listener(nullptr, nullptr);
    on_data_.reset();
  }

  /// Number of currently matched writers (DDS subscription-matched status, current_count).
  [[nodiscard]] int matched_writers() const { return core_.matched_writers(); }
  /// Blocks (on a waitset, no polling) until at least `min_count` writers are matched or `timeout`
  /// passes. Returns whether the count was reached.
  bool wait_for_writers(int min_count, std::chrono::nanoseconds timeout) const {
    return core_.wait_for_writers(min_count, timeout.count());
  }

  /// What the matched writer `writer_handle` (SampleMeta::writer_handle) announces of itself.
  /// Allocates: once per writer, not per sample.
  [[nodiscard]] WriterAnnouncement describe_writer(uint64_t writer_handle) const {
    return core_.describe_writer(writer_handle);
  }

  [[nodiscard]] const std::string& topic_name() const noexcept { return core_.topic_name(); }
  [[nodiscard]] dds_entity_t handle() const noexcept { return core_.handle(); }

 private:
  std::unique_ptr<std::function<void()>> on_data_;  // before core_: outlives the reader entity's listener
  detail::ReaderCore core_;
};

}  // namespace teleop::dds
