#pragma once
/// TopicTraits of ROS 2's standard messages (idl/ros2.idl, compiled into "ros2.h"): what the ROS 2
/// mode's writers publish (runtime/ros2_mirror.hpp, docs/topics.md#ros-2-mode).
#include "dds/topic_traits.hpp"
#include "ros2.h"

namespace teleop::dds {

template <>
struct TopicTraits<sensor_msgs_msg_dds__JointState_> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &sensor_msgs_msg_dds__JointState__desc; }
  static constexpr const char* type_name = "sensor_msgs::msg::dds_::JointState_";
};

template <>
struct TopicTraits<geometry_msgs_msg_dds__PoseStamped_> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &geometry_msgs_msg_dds__PoseStamped__desc; }
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::PoseStamped_";
};

template <>
struct TopicTraits<geometry_msgs_msg_dds__TwistStamped_> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &geometry_msgs_msg_dds__TwistStamped__desc; }
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::TwistStamped_";
};

template <>
struct TopicTraits<geometry_msgs_msg_dds__WrenchStamped_> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &geometry_msgs_msg_dds__WrenchStamped__desc; }
  static constexpr const char* type_name = "geometry_msgs::msg::dds_::WrenchStamped_";
};

}  // namespace teleop::dds
