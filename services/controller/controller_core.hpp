#pragma once
/// The controller without DDS: PD+G on the slave (seed 002 eq. 2.2). The reference arrives in task
/// space (the master's tip, or the station's setpoint), is mapped into the slave's workspace
/// (target = offset + scale * reference) and into the slave's joints by the slave's IK.
#include <optional>
#include <string>

#include "control/pd_gravity.hpp"
#include "control/task_to_joint.hpp"
#include "runtime/messages.hpp"

namespace teleop::controller {

struct ControllerSettings {
  std::string robot_id;            ///< robot commanded; states of any other robot are rejected
  control::PdForm form = control::PdForm::tracking;
  control::PdGains gains;
  double reference_scale = 1.0;    ///< [-]
  Vector3 reference_offset_m = Vector3::Zero();  ///< [m] in the slave's base frame
  double state_timeout_s = 0.05;   ///< no valid state for longer -> stop commanding [s]
};

/// One computed command and what it was computed from.
struct Command {
  JointVector tau;                 ///< saturated to the model's limits [N m]
  JointVector qd, dqd;             ///< joint target [rad], [rad/s]
  control::TaskTarget target;      ///< task-space target in the slave's frame
  uint64_t state_sequence = 0;
  int64_t state_source_time_ns = 0;
  uint64_t reference_sequence = 0;
  int64_t reference_source_time_ns = 0;
};

class ControllerCore {
 public:
  ControllerCore(const robots::RobotModel& model, ControllerSettings settings);

  /// Offers a received joint state at controller time `now_s`; invalid ones are counted and dropped.
  runtime::Rejection offer_state(const teleop_msg_JointState& state, double now_s);
  /// Offers a received task-space reference; invalid ones are counted and dropped.
  runtime::Rejection offer_reference(const teleop_msg_TaskState& reference);

  /// The command for time `now_s`, or nothing while there is no fresh state or no reference yet.
  std::optional<Command> step(double now_s);

  const runtime::RejectionCounters& state_counters() const { return state_counters_; }
  const runtime::RejectionCounters& reference_counters() const { return reference_counters_; }
  /// References whose mapped target was outside the slave's workspace (last target held).
  int64_t unreachable_references() const { return unreachable_; }
  int64_t saturated_commands() const { return saturated_; }

 private:
  const robots::RobotModel& model_;
  ControllerSettings settings_;
  runtime::JointBounds bounds_;
  // newest valid inputs
  bool have_state_ = false, have_reference_ = false;
  double state_time_s_ = 0;
  JointVector q_, dq_;
  uint64_t state_seq_ = 0;
  int64_t state_stamp_ = 0;
  control::TaskTarget reference_;
  uint64_t reference_seq_ = 0;
  int64_t reference_stamp_ = 0;
  std::optional<control::JointTarget> joint_target_;
  runtime::RejectionCounters state_counters_, reference_counters_;
  int64_t unreachable_ = 0;
  int64_t saturated_ = 0;
};

}  // namespace teleop::controller
