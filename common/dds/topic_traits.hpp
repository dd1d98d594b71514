#pragma once
/// Binds each generated IDL type (teleop.h) to its Cyclone type descriptor.
#include "teleop.h"

namespace teleop::dds {

/// Specialised for every message type: `descriptor()` (generated teleop_msg_X_desc) and
/// `type_name` (the IDL scoped name). The primary template is undefined, so Topic<T> of an
/// unknown type fails to compile.
template <class T>
struct TopicTraits;

template <>
struct TopicTraits<teleop_msg_JointState> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_JointState_desc; }
  static constexpr const char* type_name = "teleop::msg::JointState";
};

template <>
struct TopicTraits<teleop_msg_TaskState> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_TaskState_desc; }
  static constexpr const char* type_name = "teleop::msg::TaskState";
};

template <>
struct TopicTraits<teleop_msg_JointEffortCommand> {
  static const dds_topic_descriptor_t* descriptor() noexcept {
    return &teleop_msg_JointEffortCommand_desc;
  }
  static constexpr const char* type_name = "teleop::msg::JointEffortCommand";
};

template <>
struct TopicTraits<teleop_msg_Wrench> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_Wrench_desc; }
  static constexpr const char* type_name = "teleop::msg::Wrench";
};

template <>
struct TopicTraits<teleop_msg_JointEffort> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_JointEffort_desc; }
  static constexpr const char* type_name = "teleop::msg::JointEffort";
};

template <>
struct TopicTraits<teleop_msg_OperatorConsole> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_OperatorConsole_desc; }
  static constexpr const char* type_name = "teleop::msg::OperatorConsole";
};

template <>
struct TopicTraits<teleop_msg_ChannelPort> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_ChannelPort_desc; }
  static constexpr const char* type_name = "teleop::msg::ChannelPort";
};

template <>
struct TopicTraits<teleop_msg_RunControl> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_RunControl_desc; }
  static constexpr const char* type_name = "teleop::msg::RunControl";
};

template <>
struct TopicTraits<teleop_msg_DelayProbe> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_DelayProbe_desc; }
  static constexpr const char* type_name = "teleop::msg::DelayProbe";
};

template <>
struct TopicTraits<teleop_msg_DelayReply> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_DelayReply_desc; }
  static constexpr const char* type_name = "teleop::msg::DelayReply";
};

template <>
struct TopicTraits<teleop_msg_DelayEstimate> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_DelayEstimate_desc; }
  static constexpr const char* type_name = "teleop::msg::DelayEstimate";
};

template <>
struct TopicTraits<teleop_msg_LockstepClock> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_LockstepClock_desc; }
  static constexpr const char* type_name = "teleop::msg::LockstepClock";
};

template <>
struct TopicTraits<teleop_msg_AgentMessage> {
  static const dds_topic_descriptor_t* descriptor() noexcept { return &teleop_msg_AgentMessage_desc; }
  static constexpr const char* type_name = "teleop::msg::AgentMessage";
};

/// Whether each writer of T numbers its samples forward (sequence_number, one more per sample): the
/// control links' types. A reader drops a sample of such a writer whose number goes back or repeats
/// (WriterFilter). The delay probes and replies number per link, not per writer.
template <class T>
inline constexpr bool kIncreasingSequence = false;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_JointState> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_TaskState> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_JointEffortCommand> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_Wrench> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_JointEffort> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_OperatorConsole> = true;
template <>
inline constexpr bool kIncreasingSequence<teleop_msg_ChannelPort> = true;

/// Satisfied by the message types that have a TopicTraits specialisation.
template <class T>
concept MessageType = requires {
  { TopicTraits<T>::descriptor() };
  { TopicTraits<T>::type_name };
};

}  // namespace teleop::dds
