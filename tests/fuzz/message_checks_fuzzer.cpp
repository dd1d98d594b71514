// libFuzzer harness of the checks every received DDS sample passes (issue 12, item 6):
// runtime::check_joint_state, check_effort_command, check_task_state and the force types' checks
// (check_wrench, check_joint_effort, check_console, check_channel_port; issue 24) on arbitrary bytes laid
// into the IDL C structs (as a corrupt or hostile peer could send them). The checks must never
// crash, and a sample they accept must hold only finite values within the bounds they were given,
// for the robot they were given: otherwise the harness aborts, which libFuzzer reports as a crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "runtime/messages.hpp"

namespace {

using teleop::runtime::Rejection;

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "message_checks_fuzzer: %s\n", what);
  std::abort();
}

/// Copies up to sizeof(T) bytes of the input into a zeroed T (the rest of a short input stays 0).
template <typename T>
T from_bytes(const uint8_t* data, std::size_t size) {
  T m;
  std::memset(&m, 0, sizeof m);
  std::memcpy(&m, data, size < sizeof m ? size : sizeof m);
  return m;
}

bool finite_within(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > bound) return false;
  return true;
}

constexpr std::string_view kRobot = "slave";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // First byte: which message, and the receiver's joint count (1..kMaxJoints).
  const int which = data[0] % 7;
  const int dof = 1 + (data[0] / 7) % teleop::kMaxJoints;
  ++data;
  --size;
  teleop::runtime::JointBounds bounds;
  bounds.q_min = teleop::JointVector::Constant(dof, -2.0);
  bounds.q_max = teleop::JointVector::Constant(dof, 2.0);
  switch (which) {
    case 0: {
      auto m = from_bytes<teleop_msg_JointState>(data, size);
      const auto r = teleop::runtime::check_joint_state(m, kRobot, dof, bounds);
      if (r == Rejection::none) {
        if (!teleop::runtime::same_robot(m.robot_id, kRobot) || m.joint_count != dof) broken("JointState of another robot or joint count accepted");
        for (int i = 0; i < dof; ++i)
          if (!(m.position[i] >= -2.0 && m.position[i] <= 2.0)) broken("JointState position outside the bounds accepted");
        if (!finite_within(m.velocity, dof, bounds.max_abs_velocity_rad_s) ||
            !finite_within(m.effort, dof, bounds.max_abs_effort_nm))
          broken("JointState with a non-finite or implausible velocity or effort accepted");
      }
      break;
    }
    case 1: {
      auto m = from_bytes<teleop_msg_JointEffortCommand>(data, size);
      const auto r = teleop::runtime::check_effort_command(m, kRobot, dof, 10.0);
      if (r == Rejection::none) {
        if (!teleop::runtime::same_robot(m.robot_id, kRobot) || m.joint_count != dof) broken("command of another robot or joint count accepted");
        if (!finite_within(m.effort, dof, 10.0)) broken("command with a non-finite or implausible effort accepted");
      }
      break;
    }
    case 3: {
      auto m = from_bytes<teleop_msg_Wrench>(data, size);
      if (teleop::runtime::check_wrench(m, kRobot, 20.0) == Rejection::none &&
          (!teleop::runtime::same_robot(m.robot_id, kRobot) || !finite_within(m.force, 3, 20.0) ||
           !finite_within(m.torque, 3, teleop::runtime::kImplausibleTorqueNm)))
        broken("Wrench of another robot, non-finite or beyond its limits accepted");
      break;
    }
    case 4: {
      auto m = from_bytes<teleop_msg_JointEffort>(data, size);
      if (teleop::runtime::check_joint_effort(m, kRobot, dof, 10.0) == Rejection::none &&
          (!teleop::runtime::same_robot(m.robot_id, kRobot) || m.joint_count != dof || !finite_within(m.effort, dof, 10.0)))
        broken("JointEffort of another robot or joint count, non-finite or implausible accepted");
      break;
    }
    case 5: {
      auto m = from_bytes<teleop_msg_OperatorConsole>(data, size);
      if (teleop::runtime::check_console(m, kRobot) == Rejection::none &&
          (!teleop::runtime::same_robot(m.robot_id, kRobot) || !(m.force_feedback_scale >= 0.0 && m.force_feedback_scale <= 1.0)))
        broken("OperatorConsole of another robot or with a scale outside [0, 1] accepted");
      break;
    }
    case 6: {
      auto m = from_bytes<teleop_msg_ChannelPort>(data, size);
      const auto energy_ok = [](double e) { return e >= 0.0 && e <= teleop::runtime::kImplausibleEnergyJ; };
      if (teleop::runtime::check_channel_port(m, kRobot) == Rejection::none &&
          (!teleop::runtime::same_robot(m.robot_id, kRobot) || !energy_ok(m.energy_in_j) || !energy_ok(m.energy_out_j) ||
           !finite_within(m.wave, 3, teleop::runtime::kImplausibleWave)))
        broken("ChannelPort of another robot, with a negative, non-finite or implausible energy or wave accepted");
      break;
    }
    default: {
      auto m = from_bytes<teleop_msg_TaskState>(data, size);
      const auto r = teleop::runtime::check_task_state(m, 1.0, 5.0);
      if (r == Rejection::none && (!finite_within(m.position, 3, 1.0) || !finite_within(m.velocity, 3, 5.0)))
        broken("TaskState with a non-finite or implausible position or velocity accepted");
      break;
    }
  }
  return 0;
}
