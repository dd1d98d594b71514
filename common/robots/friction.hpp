#pragma once
/// Joint friction for simulated plants (the seed's printed models have none).
#include <string_view>

#include "core/types.hpp"

namespace teleop::robots {

/// Viscous plus smoothed Coulomb friction, acting against the joint velocity:
///   tau_f,i = viscous_i dq_i + coulomb_i tanh(dq_i / coulomb_smoothing_velocity).
/// The tanh keeps the plant an ODE (no stick-slip switching); a smaller smoothing velocity is
/// closer to ideal Coulomb friction but stiffer (explicit RK4 needs dt < ~2.8 h_min v_s / coulomb).
/// Default-constructed friction is zero: empty vectors act as all zeros of any size.
struct JointFriction {
  JointVector viscous;   ///< viscous coefficient b_i >= 0 [N m s/rad] (empty = zero)
  JointVector coulomb;   ///< Coulomb level F_c,i >= 0 [N m] (empty = zero)
  double coulomb_smoothing_velocity = 0.01;  ///< v_s > 0 of the tanh [rad/s]

  /// Friction torque opposing dq [N m], size dq.size(); subtract it from the applied torque.
  /// @throws std::invalid_argument if a non-empty coefficient vector has the wrong size or
  ///         v_s <= 0 while coulomb is non-empty.
  JointVector torque(const JointVector& dq) const;
  /// Dissipated power dq^T tau_f(dq) >= 0 [W].
  double dissipated_power(const JointVector& dq) const { return dq.dot(torque(dq)); }
};

/// The nominal friction of a registered robot model (RobotModelEntry::nominal_friction, none: zero);
/// the built-ins' values and their provenance in docs/models.md. @throws std::invalid_argument on an
/// unregistered name.
JointFriction nominal_friction(std::string_view robot_name);

}  // namespace teleop::robots
