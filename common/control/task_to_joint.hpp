#pragma once
#include <optional>

#include "control/joint_reference.hpp"
#include "control/reference.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

/// Maps a task-space target to joint space with the model's inverse kinematics: q = IK(p) and
/// dq = J(q)^-1 v (least squares; zero velocity where J is near singular, condition > 1e6).
/// @return nullopt if p is unreachable or outside the joint limits.
std::optional<JointTarget> task_to_joint(const robots::RobotModel& model, const TaskTarget& target);

}  // namespace teleop::control
