#include "runtime/messages.hpp"

namespace teleop::runtime {

namespace {
bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
bool within(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (std::abs(v[i]) > bound) return false;
  return true;
}
}  // namespace

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::none: return "accepted";
    case Rejection::wrong_robot: return "wrong_robot";
    case Rejection::joint_count: return "joint_count";
    case Rejection::non_finite: return "non_finite";
    case Rejection::out_of_range: return "out_of_range";
    case Rejection::too_old: return "too_old";
  }
  return "?";
}

void RejectionCounters::count(Rejection r) {
  switch (r) {
    case Rejection::none: ++accepted; break;
    case Rejection::wrong_robot: ++wrong_robot; break;
    case Rejection::joint_count: ++joint_count; break;
    case Rejection::non_finite: ++non_finite; break;
    case Rejection::out_of_range: ++out_of_range; break;
    case Rejection::too_old: ++too_old; break;
  }
}

Rejection check_joint_state(const teleop_msg_JointState& m, std::string_view robot_id, int dof, const JointBounds& b) {
  if (!same_robot(m.robot_id, robot_id)) return Rejection::wrong_robot;
  if (m.joint_count != dof) return Rejection::joint_count;
  if (!all_finite(m.position, dof) || !all_finite(m.velocity, dof) || !all_finite(m.effort, dof))
    return Rejection::non_finite;
  for (int i = 0; i < dof; ++i)
    if (m.position[i] < b.q_min(i) || m.position[i] > b.q_max(i)) return Rejection::out_of_range;
  if (!within(m.velocity, dof, b.max_abs_velocity_rad_s) || !within(m.effort, dof, b.max_abs_effort_nm))
    return Rejection::out_of_range;
  return Rejection::none;
}

namespace {
/// The checks of a sample of joint efforts (a command or a measurement): robot, count, finite, bound.
template <class M>
Rejection check_efforts(const M& m, std::string_view robot_id, int dof, double max_abs_effort_nm) {
  if (!same_robot(m.robot_id, robot_id)) return Rejection::wrong_robot;
  if (m.joint_count != dof) return Rejection::joint_count;
  if (!all_finite(m.effort, dof)) return Rejection::non_finite;
  if (!within(m.effort, dof, max_abs_effort_nm)) return Rejection::out_of_range;
  return Rejection::none;
}
}  // namespace

Rejection check_effort_command(const teleop_msg_JointEffortCommand& m, std::string_view robot_id, int dof,
                               double max_abs_effort_nm) {
  return check_efforts(m, robot_id, dof, max_abs_effort_nm);
}

Rejection check_task_state(const teleop_msg_TaskState& m, double max_abs_position_m, double max_abs_velocity_m_s) {
  if (!all_finite(m.position, 3) || !all_finite(m.velocity, 3)) return Rejection::non_finite;
  if (!within(m.position, 3, max_abs_position_m) || !within(m.velocity, 3, max_abs_velocity_m_s))
    return Rejection::out_of_range;
  return Rejection::none;
}

Rejection check_wrench(const teleop_msg_Wrench& m, std::string_view robot_id, double max_abs_force_n) {
  if (!same_robot(m.robot_id, robot_id)) return Rejection::wrong_robot;
  if (!all_finite(m.force, 3) || !all_finite(m.torque, 3)) return Rejection::non_finite;
  if (!within(m.force, 3, max_abs_force_n) || !within(m.torque, 3, kImplausibleTorqueNm)) return Rejection::out_of_range;
  return Rejection::none;
}

Rejection check_joint_effort(const teleop_msg_JointEffort& m, std::string_view robot_id, int dof,
                             double max_abs_effort_nm) {
  return check_efforts(m, robot_id, dof, max_abs_effort_nm);
}

Rejection check_console(const teleop_msg_OperatorConsole& m, std::string_view robot_id) {
  if (!same_robot(m.robot_id, robot_id)) return Rejection::wrong_robot;
  if (!std::isfinite(m.force_feedback_scale)) return Rejection::non_finite;
  if (m.force_feedback_scale < 0.0 || m.force_feedback_scale > 1.0) return Rejection::out_of_range;
  return Rejection::none;
}

Rejection check_channel_port(const teleop_msg_ChannelPort& m, std::string_view robot_id) {
  if (!same_robot(m.robot_id, robot_id)) return Rejection::wrong_robot;
  if (!std::isfinite(m.energy_in_j) || !std::isfinite(m.energy_out_j) || !all_finite(m.wave, 3)) return Rejection::non_finite;
  const auto energy_ok = [](double e) { return e >= 0.0 && e <= kImplausibleEnergyJ; };
  if (!energy_ok(m.energy_in_j) || !energy_ok(m.energy_out_j) || !within(m.wave, 3, kImplausibleWave))
    return Rejection::out_of_range;
  return Rejection::none;
}

}  // namespace teleop::runtime
