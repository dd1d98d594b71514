#pragma once
/// Tools that look at a run from outside (`teleop runs`, `teleop topic ...`, the recorder): what
/// writers a domain has, by topic, type and partition (Cyclone's built-in DCPSPublication topic),
/// and a reader of a topic whose type is known only at run time (dds/topic_types.hpp).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic_types.hpp"

namespace teleop::dds {

/// One writer another participant of the domain announces.
struct PublicationInfo {
  std::string topic;                    ///< the DDS topic name, "slave/measured_js"
  std::string type;                     ///< its type's name as announced, "teleop::msg::JointState"
  std::vector<std::string> partitions;  ///< its publisher's partitions (a run's: its run id)
  std::string writer_guid;              ///< "0x..." of its key, unique per writer
};

/// The writers the domain of `participant` has announced so far (discovery is asynchronous: give
/// it some hundred milliseconds after the participant was made). Any partition.
std::vector<PublicationInfo> publications(const Participant& participant);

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

}  // namespace teleop::dds
