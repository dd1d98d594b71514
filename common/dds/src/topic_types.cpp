#include "dds/topic_types.hpp"

namespace teleop::dds {

const TopicType* find_topic_type(std::string_view name) {
  for (const auto& t : topic_types())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace teleop::dds
