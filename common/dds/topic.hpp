#pragma once
/// A named, typed DDS topic.
#include <string>
#include <utility>

#include "dds/detail/entity.hpp"
#include "dds/participant.hpp"
#include "dds/topic_traits.hpp"

namespace teleop::dds {

/// Typed DDS topic (RAII, move-only). Creating the same name twice in one participant is allowed
/// (same type required). Topic names are configured per link; see docs/topics.md.
template <MessageType T>
class Topic {
 public:
  /// Creates topic `name` of type T. Throws DdsError naming the topic on failure.
  Topic(const Participant& participant, std::string name)
      : name_(std::move(name)),
        topic_(detail::create_topic(participant, TopicTraits<T>::descriptor(), name_)) {}

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return topic_.get(); }

 private:
  std::string name_;
  detail::Handle topic_;
};

}  // namespace teleop::dds
