#include "robots/friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "robots/model_registry.hpp"

namespace teleop::robots {

JointVector JointFriction::torque(const JointVector& dq) const {
  const auto n = dq.size();
  if ((viscous.size() != 0 && viscous.size() != n) || (coulomb.size() != 0 && coulomb.size() != n)) {
    throw std::invalid_argument("JointFriction: coefficient size does not match dq size " +
                                std::to_string(n));
  }
  JointVector tau = JointVector::Zero(n);
  if (viscous.size() != 0) tau += viscous.cwiseProduct(dq);
  if (coulomb.size() != 0) {
    if (!(coulomb_smoothing_velocity > 0.0)) {
      throw std::invalid_argument("JointFriction: coulomb_smoothing_velocity must be > 0 rad/s");
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      tau(i) += coulomb(i) * std::tanh(dq(i) / coulomb_smoothing_velocity);
    }
  }
  return tau;
}

JointFriction nominal_friction(std::string_view robot_name) {
  const auto* entry = robot_model_registry().find(robot_name);
  if (entry == nullptr) {
    std::string known;
    for (const auto& name : robot_model_registry().names()) known += (known.empty() ? "" : ", ") + name;
    throw std::invalid_argument("nominal_friction: unknown robot model '" + std::string(robot_name) + "' (known: " +
                                known + ")");
  }
  // No entry of its own: a frictionless mechanism (seed 000's 4B-SPM, whose printed A has -0.025 on
  // the velocity diagonal that model does not produce: docs/models.md §6; give friction in the
  // scenario to add it).
  return entry->nominal_friction ? entry->nominal_friction() : JointFriction{};
}

}  // namespace teleop::robots
