#pragma once
/// A reader and a writer of a topic whose type is known only at run time (dds/topic_types.hpp), in
/// the generated C struct: what `teleop topic echo/hz/delay` read a live run with and `teleop replay`
/// publishes a recording with. The domain's writers
/// come from dds::PublicationDiscovery (dds/raw_reader.hpp), serialized samples from dds::RawReader.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic_types.hpp"

namespace teleop::dds {

/// A reader of topic `topic` whose type is `type`, in the participant's partition, with
/// `profile`'s policies. Samples come as the generated C struct of the type (`type.to_json` reads
/// them). Allocates at construction only.
class DynamicReader {
 public:
  DynamicReader(const Participant& participant, const TopicType& type, std::string topic, const QosProfile& profile);
  /// Takes every available sample and calls fn(sample, meta) for each valid one; returns how many.
  std::size_t take_each(const std::function<void(const void* sample, const SampleMeta& meta)>& fn);
  /// Blocks until a sample is there (true) or `timeout_ns` passes (false).
  bool wait_for_data(int64_t timeout_ns) { return core_.wait_for_data(timeout_ns); }
  [[nodiscard]] const TopicType& type() const noexcept { return type_; }
  [[nodiscard]] int matched_writers() const { return core_.matched_writers(); }

 private:
  const TopicType& type_;
  detail::Handle topic_;
  detail::ReaderCore core_;
  std::vector<std::max_align_t> storage_;  ///< kMaxTakeBatch samples of type_.sample_size
};

/// A writer (RAII, move-only) of topic `topic` whose type is `type`, in the participant's publisher
/// (so its partition), with `profile`'s policies. Writes are counted by the participant like a typed
/// Writer's (lockstep's per-topic counts).
class DynamicWriter {
 public:
  DynamicWriter(const Participant& participant, const TopicType& type, const std::string& topic,
                const QosProfile& profile);
  /// Publishes `sample` (a teleop_msg_X of the writer's type) with DDS source timestamp
  /// `source_timestamp_ns` [ns since the Unix epoch]. Throws DdsError on failure.
  void write(const void* sample, int64_t source_timestamp_ns) { core_.write(sample, source_timestamp_ns); }
  [[nodiscard]] int matched_readers() const { return core_.matched_readers(); }
  bool wait_for_readers(int min_count, int64_t timeout_ns) const { return core_.wait_for_readers(min_count, timeout_ns); }
  bool wait_for_acks(int64_t timeout_ns) const { return core_.wait_for_acks(timeout_ns); }
  [[nodiscard]] const TopicType& type() const noexcept { return *type_; }
  [[nodiscard]] const std::string& topic_name() const noexcept { return core_.topic_name(); }

 private:
  const TopicType* type_;
  detail::Handle topic_;
  detail::WriterCore core_;
};

}  // namespace teleop::dds
