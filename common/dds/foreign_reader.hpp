#pragma once
/// A reader of a topic that a participant outside the run writes (a ROS 2 node), in the default
/// partition, for types with sequences (ROS 2's messages, idl/ros2.idl): samples are Cyclone's loans,
/// valid during the callback, so a take allocates nothing of ours (our fixed-size readers, Reader<T>,
/// take into their own storage, which a sequence cannot be). docs/topics.md#ros-2-mode.
#include <cstddef>
#include <string>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic_traits.hpp"

namespace teleop::dds {

class ForeignReaderCore {
 public:
  ForeignReaderCore(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& topic,
                    const QosProfile& profile);
  using Callback = void (*)(void* context, const void* sample, const SampleMeta& meta);
  /// Takes every available sample, calls fn(context, sample, meta) for each valid one; returns how many.
  std::size_t take_each(Callback fn, void* context);
  [[nodiscard]] int matched_writers() const;
  [[nodiscard]] const std::string& topic_name() const noexcept { return topic_name_; }

 private:
  std::string topic_name_;
  detail::Handle topic_;
  detail::Handle reader_;
};

/// The typed ForeignReaderCore of `T`.
template <MessageType T>
class ForeignReader {
 public:
  ForeignReader(const Participant& participant, const std::string& topic, const QosProfile& profile)
      : core_(participant, TopicTraits<T>::descriptor(), topic, profile) {}
  /// fn(const T& sample, const SampleMeta& meta) for every available valid sample; returns how many.
  template <class F>
  std::size_t take_each(F&& fn) {
    return core_.take_each([](void* ctx, const void* s, const SampleMeta& m) { (*static_cast<F*>(ctx))(*static_cast<const T*>(s), m); },
                           &fn);
  }
  [[nodiscard]] int matched_writers() const { return core_.matched_writers(); }
  [[nodiscard]] const std::string& topic_name() const noexcept { return core_.topic_name(); }

 private:
  ForeignReaderCore core_;
};

}  // namespace teleop::dds
