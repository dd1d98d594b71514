#pragma once
/// A reader of any of our topics (a dds::TopicType known at run time) that takes its samples
/// SERIALIZED, as they were on the wire, and the discovery of a partition's writers: what a traffic
/// recorder needs to follow a run it did not start. Not for the 1 kHz paths (take_each copies each
/// sample into a reused buffer).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic_types.hpp"

namespace teleop::dds {

/// One serialized sample as taken (valid only during the take_each callback).
struct RawSampleView {
  /// The serialized sample: the 4-byte encapsulation header (e.g. 00 09 00 00: XCDR2 little-endian,
  /// delimited, for an @appendable struct) and the CDR body, as Cyclone received it.
  std::span<const std::byte> data;
  /// DDS source timestamp [ns since the Unix epoch] (dds_sample_info_t.source_timestamp).
  int64_t source_timestamp_ns = 0;
  /// When this process took it [ns since the Unix epoch, the run clock]. Cyclone 0.10 exposes no
  /// reception timestamp, so arrival is the take time (it includes the wait in the reader cache).
  int64_t arrival_ns = 0;
  /// The writer's instance handle (dds_sample_info_t.publication_handle).
  uint64_t writer_handle = 0;
  /// False for a dispose/unregister notification (then `data` holds the key only).
  bool valid_data = true;
};

/// A writer as announced on DCPSPublication (or by the matched-publication data of a reader).
struct PublicationInfo {
  uint64_t handle = 0;             ///< its instance handle (= RawSampleView::writer_handle)
  std::string guid;                ///< the writer's GUID, 32 hex digits
  std::string topic_name;
  std::string type_name;           ///< scoped IDL name, "teleop::msg::JointState"
  std::vector<std::string> partitions;  ///< its publisher's partitions (empty: the default one)
  Reliability reliability = Reliability::reliable;
  Durability durability = Durability::volatile_kind;
};

/// Reader (RAII, move-only) of `topic` of type `type` in the participant's subscriber (so its
/// partition), taking serialized samples (dds_takecdr).
class RawReader {
 public:
  /// Creates the topic (of `type`'s idlc descriptor) and a reader on it with every policy of
  /// `profile`. Throws DdsError on failure.
  RawReader(const Participant& participant, const TopicType& type, const std::string& topic,
            const QosProfile& profile);

  /// Takes every available sample and calls `fn(const RawSampleView&)` for each (invalid ones too,
  /// flagged). Returns the number of samples taken.
  template <class F>
  std::size_t take_each(F&& fn) {
    std::size_t count = 0;
    for (;;) {
      const std::size_t n = take_batch();
      for (std::size_t i = 0; i < n; ++i) fn(std::as_const(batch_[i]));
      count += n;
      if (n < kBatch) return count;
    }
  }

  /// What Cyclone knows of the matched writer `writer_handle` (nothing once it is no longer matched).
  [[nodiscard]] std::optional<PublicationInfo> describe_writer(uint64_t writer_handle) const;
  [[nodiscard]] int matched_writers() const;
  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }
  [[nodiscard]] const TopicType& type() const noexcept { return *type_; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return reader_.get(); }

 private:
  static constexpr std::size_t kBatch = 32;
  std::size_t take_batch();
  const TopicType* type_;
  std::string topic_name_;
  detail::Handle topic_;
  detail::Handle reader_;
  std::vector<std::vector<std::byte>> buffers_ = std::vector<std::vector<std::byte>>(kBatch);  // reused
  std::vector<RawSampleView> batch_ = std::vector<RawSampleView>(kBatch);
};

/// Follows DCPSPublication (Cyclone's built-in topic of the domain's writers, every partition):
/// take_new() hands out each writer once, when it is discovered.
class PublicationDiscovery {
 public:
  /// On `participant`'s domain. Throws DdsError on failure.
  explicit PublicationDiscovery(const Participant& participant);
  /// The writers discovered since the last call (the participant's own included).
  std::vector<PublicationInfo> take_new();
  /// Blocks until a writer is discovered (true) or `timeout` passes (false).
  bool wait(std::chrono::nanoseconds timeout);

 private:
  detail::Handle reader_;
  detail::Handle waitset_;
  detail::Handle condition_;  // declared last: deleted (detached) first
};

}  // namespace teleop::dds
