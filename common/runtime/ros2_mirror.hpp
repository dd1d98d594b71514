#pragma once
/// The ROS 2 mode's mirror of a robot's state (scenario key `ros2: true`, docs/topics.md#ros-2-mode):
/// what a station or plant publishes on <js_topic> and <cp_topic>, published again in ROS 2's names
/// and standard messages, so ROS 2 tools (ros2 topic echo, rviz, PlotJuggler) and other DDS vendors
/// see the run without a bridge:
///
///   rt/<js_topic>   sensor_msgs/JointState    name <robot>_joint<i>, position, velocity, effort
///   rt/<cp_topic>   geometry_msgs/PoseStamped  the tip position, orientation identity (3-dof tips)
///   rt/<cv_topic>   geometry_msgs/TwistStamped the tip velocity (linear; angular 0); <cv_topic> is
///                   <cp_topic> with its "_cp" suffix made "_cv" (CRTK's measured_cv), else + "_cv"
///
/// and a controller its commands (servo_jf) as rt/<command topic>, sensor_msgs/JointState with
/// efforts only (CRTK's servo_jf), through Ros2JointStateWriter; a force (measured_cf, servo_cf) as
/// rt/<topic>, geometry_msgs/WrenchStamped, through Ros2WrenchWriter.
///
/// Every header has the sample's source time stamp and frame_id "<robot>_base". The types are @final
/// (XCDR1, plain CDR, as ROS 2 and Fast DDS read it); our own topics keep their @appendable types.
/// The writers are reliable, keep-last 1000 ("telemetry", one second at 1 kHz), in the default partition (ROS 2 nodes use
/// no partitions: runs that share a domain share these topics, so give each its own domain_id, as
/// ROS_DOMAIN_ID separates ROS 2 systems), and uncounted: no service of the run reads them, so
/// lockstep waits for nothing of theirs. publish() does not allocate.
#include <array>
#include <cstdint>
#include <string>

#include "core/types.hpp"
#include "dds/participant.hpp"
#include "dds/ros2_topic_traits.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "runtime/messages.hpp"

namespace teleop::runtime {

/// A ROS 2 controller's command (sensor_msgs/JointState, its efforts: CRTK's servo_jf) as our
/// JointEffortCommand for `robot_id`, numbered `sequence`, stamped with its header's time, so the
/// plant checks it like any command: another joint count than the robot's (more efforts than
/// kMaxJoints give a count the check refuses), a non-finite or out-of-range effort is rejected.
teleop_msg_JointEffortCommand command_from_ros2(const sensor_msgs_msg_dds__JointState_& joint_state,
                                                const std::string& robot_id, uint64_t sequence);

/// "rt/" + `topic`: ROS 2's DDS name of the ROS topic "/<topic>".
std::string ros2_topic_name(const std::string& topic);
/// The twist topic beside the pose topic `cp_topic`: ".../measured_cp" -> ".../measured_cv".
std::string twist_topic_of(const std::string& cp_topic);

/// A writer of sensor_msgs/JointState on `topic` for robot `robot_id` (names `<robot>_joint<i>`,
/// frame_id `<robot>_base`) over preallocated storage: publish() does not allocate.
class Ros2JointStateWriter {
 public:
  Ros2JointStateWriter(dds::Participant& participant, const std::string& robot_id, const std::string& topic);
  Ros2JointStateWriter(const Ros2JointStateWriter&) = delete;
  Ros2JointStateWriter& operator=(const Ros2JointStateWriter&) = delete;
  /// Publishes `n` joints (<= kMaxJoints) stamped `stamp_ns`; a null array is an empty sequence (as
  /// ROS 2 sends a command with efforts only).
  void publish(int64_t stamp_ns, int64_t dds_time_ns, int n, const double* position, const double* velocity,
               const double* effort);

 private:
  std::string frame_id_;
  std::array<std::string, kMaxJoints> names_;
  std::array<char*, kMaxJoints> name_ptrs_{};
  std::array<double, kMaxJoints> position_{}, velocity_{}, effort_{};
  sensor_msgs_msg_dds__JointState_ sample_{};
  dds::Topic<sensor_msgs_msg_dds__JointState_> topic_;
  dds::Writer<sensor_msgs_msg_dds__JointState_> writer_;
};

/// A writer of geometry_msgs/WrenchStamped on rt/<topic> (a force: measured_cf, servo_cf; torque 0 for
/// the 3-dof devices' point contacts), frame_id `<robot>_base`. publish() does not allocate.
class Ros2WrenchWriter {
 public:
  Ros2WrenchWriter(dds::Participant& participant, const std::string& robot_id, const std::string& topic);
  Ros2WrenchWriter(const Ros2WrenchWriter&) = delete;
  Ros2WrenchWriter& operator=(const Ros2WrenchWriter&) = delete;
  /// Publishes `force_n` [N] stamped `stamp_ns`.
  void publish(int64_t stamp_ns, int64_t dds_time_ns, const Vector3& force_n);

 private:
  std::string frame_id_;
  geometry_msgs_msg_dds__WrenchStamped_ sample_{};
  dds::Topic<geometry_msgs_msg_dds__WrenchStamped_> topic_;
  dds::Writer<geometry_msgs_msg_dds__WrenchStamped_> writer_;
};

class Ros2StateMirror {
 public:
  Ros2StateMirror(dds::Participant& participant, const std::string& robot_id, const std::string& js_topic,
                  const std::string& cp_topic);
  Ros2StateMirror(const Ros2StateMirror&) = delete;
  Ros2StateMirror& operator=(const Ros2StateMirror&) = delete;

  /// Publishes the state sampled at `stamp_ns` [ns since the Unix epoch] (the header's stamp) with
  /// DDS source time stamp `dds_time_ns`.
  void publish(int64_t stamp_ns, int64_t dds_time_ns, const JointVector& q, const JointVector& dq, const JointVector& tau,
               const Vector3& tip, const Vector3& tip_velocity);

 private:
  std::string frame_id_;
  Ros2JointStateWriter js_;
  geometry_msgs_msg_dds__PoseStamped_ pose_{};
  geometry_msgs_msg_dds__TwistStamped_ twist_{};
  dds::Topic<geometry_msgs_msg_dds__PoseStamped_> pose_topic_;
  dds::Topic<geometry_msgs_msg_dds__TwistStamped_> twist_topic_;
  dds::Writer<geometry_msgs_msg_dds__PoseStamped_> pose_writer_;
  dds::Writer<geometry_msgs_msg_dds__TwistStamped_> twist_writer_;
};

}  // namespace teleop::runtime
