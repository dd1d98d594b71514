#pragma once
/// Publishes one robot's measured joint state (measured_js) and tip state (measured_cp): shared by
/// every service that simulates a device (station, plant). In the ROS 2 mode also their mirror in
/// ROS 2's names and messages (runtime/ros2_mirror.hpp).
#include <memory>
#include <string>

#include "core/types.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "runtime/messages.hpp"
#include "runtime/ros2_mirror.hpp"

namespace teleop::runtime {

class RobotStatePublisher {
 public:
  RobotStatePublisher(dds::Participant& participant, const std::string& robot_id, const std::string& js_topic,
                      const std::string& cp_topic, const dds::QosProfile& qos, bool ros2 = false)
      : js_topic_(participant, js_topic),
        cp_topic_(participant, cp_topic),
        js_writer_(participant, js_topic_, qos),
        cp_writer_(participant, cp_topic_, qos) {
    set_robot_id(js_.robot_id, robot_id);
    set_robot_id(cp_.robot_id, robot_id);
    if (ros2) ros2_ = std::make_unique<Ros2StateMirror>(participant, robot_id, js_topic, cp_topic);
  }

  /// Publishes the state sampled at `source_time_ns` (application clock, written into the messages)
  /// with the next sequence number; `dds_time_ns` (CLOCK_REALTIME) is the DDS source time stamp.
  void publish(int64_t source_time_ns, int64_t dds_time_ns, const JointVector& q, const JointVector& dq, const JointVector& tau,
               const Vector3& tip, const Vector3& tip_velocity) {
    ++sequence_;
    fill_joint_state(js_, sequence_, source_time_ns, q, dq, tau);
    cp_.sequence_number = sequence_;
    cp_.source_time_ns = source_time_ns;
    for (int i = 0; i < 3; ++i) {
      cp_.position[i] = tip(i);
      cp_.velocity[i] = tip_velocity(i);
    }
    js_writer_.write(js_, dds_time_ns);
    cp_writer_.write(cp_, dds_time_ns);
    if (ros2_) ros2_->publish(source_time_ns, dds_time_ns, q, dq, tau, tip, tip_velocity);
  }

  uint64_t sequence() const { return sequence_; }

 private:
  dds::Topic<teleop_msg_JointState> js_topic_;
  dds::Topic<teleop_msg_TaskState> cp_topic_;
  dds::Writer<teleop_msg_JointState> js_writer_;
  dds::Writer<teleop_msg_TaskState> cp_writer_;
  teleop_msg_JointState js_{};
  teleop_msg_TaskState cp_{};
  uint64_t sequence_ = 0;
  std::unique_ptr<Ros2StateMirror> ros2_;  ///< the ROS 2 mode's mirror, or null
};

}  // namespace teleop::runtime
