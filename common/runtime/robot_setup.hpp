#pragma once
/// Builds a robot instance's model and simulated friction from its scenario entry.
#include <memory>

#include "config/scenario.hpp"
#include "robots/friction.hpp"
#include "robots/robot_model.hpp"

namespace teleop::runtime {

inline JointVector to_joint_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// The friction a simulator applies: the scenario's values, else the model's documented defaults.
inline robots::JointFriction simulated_friction(const config::RobotConfig& robot) {
  if (!robot.friction_given) return robots::nominal_friction(robot.model);
  robots::JointFriction f;
  f.viscous = to_joint_vector(robot.friction.viscous_nms_per_rad);
  f.coulomb = to_joint_vector(robot.friction.coulomb_nm);
  f.coulomb_smoothing_velocity = robot.friction.smoothing_velocity_rad_s;
  return f;
}

}  // namespace teleop::runtime
