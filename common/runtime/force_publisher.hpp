#pragma once
/// Publishes the force topics of a bilateral run (docs/bilateral.md): a tip Wrench (measured_cf,
/// servo_cf) and a JointEffort (measured_jf), numbered like the state they go with, and the
/// ChannelPort one end of a two-port passivity method sends the other.
#include <memory>
#include <string>

#include "core/types.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "runtime/ros2_mirror.hpp"
#include "runtime/messages.hpp"

namespace teleop::runtime {

class WrenchPublisher {
 public:
  /// `ros2`: the ROS 2 mode's mirror too, geometry_msgs/WrenchStamped on rt/<topic>.
  WrenchPublisher(dds::Participant& participant, const std::string& robot_id, const std::string& topic,
                  const dds::QosProfile& qos, bool ros2 = false)
      : topic_(participant, topic), writer_(participant, topic_, qos) {
    set_robot_id(sample_.robot_id, robot_id);
    if (ros2) ros2_ = std::make_unique<Ros2WrenchWriter>(participant, robot_id, topic);
  }
  /// Publishes `force_n` [N] sampled at `source_time_ns` (application clock) as sample `sequence`;
  /// `dds_time_ns` is the DDS source time stamp.
  void publish(uint64_t sequence, int64_t source_time_ns, int64_t dds_time_ns, const Vector3& force_n) {
    fill_wrench(sample_, sequence, source_time_ns, force_n);
    writer_.write(sample_, dds_time_ns);
    if (ros2_) ros2_->publish(source_time_ns, dds_time_ns, force_n);
  }

 private:
  dds::Topic<teleop_msg_Wrench> topic_;
  dds::Writer<teleop_msg_Wrench> writer_;
  teleop_msg_Wrench sample_{};
  std::unique_ptr<Ros2WrenchWriter> ros2_;  ///< the ROS 2 mode's mirror, or null
};

class JointEffortPublisher {
 public:
  JointEffortPublisher(dds::Participant& participant, const std::string& robot_id, const std::string& topic,
                       const dds::QosProfile& qos)
      : topic_(participant, topic), writer_(participant, topic_, qos) {
    set_robot_id(sample_.robot_id, robot_id);
  }
  /// Publishes `effort_nm` [N m] as sample `sequence` (as WrenchPublisher::publish).
  void publish(uint64_t sequence, int64_t source_time_ns, int64_t dds_time_ns, const JointVector& effort_nm) {
    sample_.sequence_number = sequence;
    sample_.source_time_ns = source_time_ns;
    sample_.joint_count = static_cast<uint8_t>(effort_nm.size());
    to_array(effort_nm, sample_.effort);
    writer_.write(sample_, dds_time_ns);
  }

 private:
  dds::Topic<teleop_msg_JointEffort> topic_;
  dds::Writer<teleop_msg_JointEffort> writer_;
  teleop_msg_JointEffort sample_{};
};

class ChannelPortPublisher {
 public:
  ChannelPortPublisher(dds::Participant& participant, const std::string& robot_id, const std::string& topic,
                       const dds::QosProfile& qos)
      : topic_(participant, topic), writer_(participant, topic_, qos) {
    set_robot_id(sample_.robot_id, robot_id);
  }
  /// Publishes the port's energy into and out of the channel so far [J] and its wave [sqrt(W)] as
  /// sample `sequence` (as WrenchPublisher::publish).
  void publish(uint64_t sequence, int64_t source_time_ns, int64_t dds_time_ns, double energy_in_j, double energy_out_j,
               const Vector3& wave = Vector3::Zero()) {
    sample_.sequence_number = sequence;
    sample_.source_time_ns = source_time_ns;
    sample_.energy_in_j = energy_in_j;
    sample_.energy_out_j = energy_out_j;
    for (int i = 0; i < 3; ++i) sample_.wave[i] = wave(i);
    writer_.write(sample_, dds_time_ns);
  }

 private:
  dds::Topic<teleop_msg_ChannelPort> topic_;
  dds::Writer<teleop_msg_ChannelPort> writer_;
  teleop_msg_ChannelPort sample_{};
};

}  // namespace teleop::runtime
