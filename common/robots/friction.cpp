#include "robots/friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "robots/phantom_omni.hpp"
#include "robots/phantom_premium.hpp"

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
  if (robot_name == "phantom_premium") return phantom_premium::nominal_friction();
  if (robot_name == "phantom_omni") return phantom_omni::nominal_friction();
  // Seed 000 states a frictionless mechanism (its printed A has -0.025 on the velocity diagonal,
  // which that model does not produce: docs/models.md §6); give friction in the scenario to add it.
  if (robot_name == "spm4b") return {};
  throw std::invalid_argument("nominal_friction: unknown robot model '" + std::string(robot_name) +
                              "' (known: phantom_omni, phantom_premium, spm4b)");
}

}  // namespace teleop::robots
