#include "runtime/ros2_mirror.hpp"

#include <algorithm>

#include "dds/qos_profiles.hpp"

namespace teleop::runtime {

namespace {

constexpr int64_t kNsPerS = 1'000'000'000;

/// The mirrors' QoS: "telemetry" (reliable) keeping the last second at 1 kHz, so a tool starved for
/// a moment catches up instead of losing samples; a keep-last writer never blocks the loop.
dds::QosProfile mirror_qos() {
  dds::QosOverrides o;
  o.history_depth = 1000;
  return dds::with_overrides(dds::qos_profile("telemetry"), o);
}

void set_stamp(std_msgs_msg_dds__Header_& h, int64_t ns) {
  int64_t sec = ns / kNsPerS, nsec = ns % kNsPerS;
  if (nsec < 0) {  // builtin_interfaces/Time: nanosec in [0, 1e9)
    nsec += kNsPerS;
    --sec;
  }
  h.stamp_.sec_ = static_cast<int32_t>(sec);
  h.stamp_.nanosec_ = static_cast<uint32_t>(nsec);
}

/// A sequence over `storage` that Cyclone only reads (never frees: _release false).
template <class Seq, class T>
void borrow(Seq& seq, T* storage, uint32_t length) {
  seq._buffer = storage;
  seq._length = length;
  seq._maximum = length;
  seq._release = false;
}

}  // namespace

std::string ros2_topic_name(const std::string& topic) { return "rt/" + topic; }

teleop_msg_JointEffortCommand command_from_ros2(const sensor_msgs_msg_dds__JointState_& joint_state,
                                                const std::string& robot_id, uint64_t sequence) {
  teleop_msg_JointEffortCommand c{};
  set_robot_id(c.robot_id, robot_id);
  c.sequence_number = sequence;
  const auto& stamp = joint_state.header_.stamp_;
  c.source_time_ns = static_cast<int64_t>(stamp.sec_) * kNsPerS + stamp.nanosec_;
  const uint32_t n = joint_state.effort_._length;
  c.joint_count = static_cast<uint8_t>(std::min<uint32_t>(n, 255));  // > kMaxJoints: refused by the check
  for (uint32_t i = 0; i < std::min<uint32_t>(n, kMaxJoints); ++i) c.effort[i] = joint_state.effort_._buffer[i];
  return c;
}

std::string twist_topic_of(const std::string& cp_topic) {
  if (cp_topic.size() > 3 && cp_topic.compare(cp_topic.size() - 3, 3, "_cp") == 0)
    return cp_topic.substr(0, cp_topic.size() - 3) + "_cv";
  return cp_topic + "_cv";
}

Ros2JointStateWriter::Ros2JointStateWriter(dds::Participant& participant, const std::string& robot_id,
                                           const std::string& topic)
    : frame_id_(robot_id + "_base"),
      topic_(participant, ros2_topic_name(topic)),
      writer_(participant, topic_, mirror_qos(), dds::Writer<sensor_msgs_msg_dds__JointState_>::OutsideTheRun{}) {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    names_[i] = robot_id + "_joint" + std::to_string(i);
    name_ptrs_[i] = names_[i].data();
  }
  sample_.header_.frame_id_ = frame_id_.data();
}

void Ros2JointStateWriter::publish(int64_t stamp_ns, int64_t dds_time_ns, int n, const double* position,
                                   const double* velocity, const double* effort) {
  const auto count = static_cast<uint32_t>(n);
  const auto fill = [&](dds_sequence_double& seq, std::array<double, kMaxJoints>& storage, const double* values) {
    if (values != nullptr) std::copy(values, values + n, storage.begin());
    borrow(seq, storage.data(), values != nullptr ? count : 0);
  };
  borrow(sample_.name_, name_ptrs_.data(), count);
  fill(sample_.position_, position_, position);
  fill(sample_.velocity_, velocity_, velocity);
  fill(sample_.effort_, effort_, effort);
  set_stamp(sample_.header_, stamp_ns);
  writer_.write(sample_, dds_time_ns);
}

Ros2WrenchWriter::Ros2WrenchWriter(dds::Participant& participant, const std::string& robot_id, const std::string& topic)
    : frame_id_(robot_id + "_base"),
      topic_(participant, ros2_topic_name(topic)),
      writer_(participant, topic_, mirror_qos(), dds::Writer<geometry_msgs_msg_dds__WrenchStamped_>::OutsideTheRun{}) {
  sample_.header_.frame_id_ = frame_id_.data();
}

void Ros2WrenchWriter::publish(int64_t stamp_ns, int64_t dds_time_ns, const Vector3& force_n) {
  set_stamp(sample_.header_, stamp_ns);
  sample_.wrench_.force_ = {force_n(0), force_n(1), force_n(2)};
  writer_.write(sample_, dds_time_ns);
}

Ros2StateMirror::Ros2StateMirror(dds::Participant& participant, const std::string& robot_id, const std::string& js_topic,
                                 const std::string& cp_topic)
    : frame_id_(robot_id + "_base"),
      js_(participant, robot_id, js_topic),
      pose_topic_(participant, ros2_topic_name(cp_topic)),
      twist_topic_(participant, ros2_topic_name(twist_topic_of(cp_topic))),
      pose_writer_(participant, pose_topic_, mirror_qos(), dds::Writer<geometry_msgs_msg_dds__PoseStamped_>::OutsideTheRun{}),
      twist_writer_(participant, twist_topic_, mirror_qos(), dds::Writer<geometry_msgs_msg_dds__TwistStamped_>::OutsideTheRun{}) {
  for (auto* h : {&pose_.header_, &twist_.header_}) h->frame_id_ = frame_id_.data();
  pose_.pose_.orientation_.w_ = 1.0;  // identity: a 3-dof tip has a position only
}

void Ros2StateMirror::publish(int64_t stamp_ns, int64_t dds_time_ns, const JointVector& q, const JointVector& dq,
                              const JointVector& tau, const Vector3& tip, const Vector3& tip_velocity) {
  js_.publish(stamp_ns, dds_time_ns, static_cast<int>(q.size()), q.data(), dq.data(), tau.data());
  set_stamp(pose_.header_, stamp_ns);
  set_stamp(twist_.header_, stamp_ns);
  pose_.pose_.position_ = {tip(0), tip(1), tip(2)};
  twist_.twist_.linear_ = {tip_velocity(0), tip_velocity(1), tip_velocity(2)};
  pose_writer_.write(pose_, dds_time_ns);
  twist_writer_.write(twist_, dds_time_ns);
}

}  // namespace teleop::runtime
