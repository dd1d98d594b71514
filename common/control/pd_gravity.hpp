#pragma once
/// PD plus gravity compensation in joint space (seed 002 eq. 2.2).
#include "core/types.hpp"

namespace teleop::control {

/// Which damping term the law uses.
enum class PdForm {
  literal,   ///< tau = Kp (qd - q) - Kd dq + G(q): the seed's printed law (damps absolute velocity,
             ///< so it lags a moving reference by about Kd dqd / Kp)
  tracking,  ///< tau = Kp (qd - q) + Kd (dqd - dq) + G(q): damping on the velocity error
};

/// Diagonal gains, size dof.
struct PdGains {
  JointVector kp;  ///< proportional gain [N m/rad] > 0
  JointVector kd;  ///< derivative gain [N m s/rad] >= 0
};

/// Joint torque of the PD+G law [N m] (unsaturated; the caller clamps to the actuator limits).
/// @param gravity  G(q) of the controller's model at the measured q [N m]
inline JointVector pd_gravity(PdForm form, const PdGains& gains, const JointVector& q, const JointVector& dq,
                              const JointVector& qd, const JointVector& dqd, const JointVector& gravity) {
  const JointVector damping_velocity = form == PdForm::tracking ? JointVector(dqd - dq) : JointVector(-dq);
  return gains.kp.cwiseProduct(qd - q) + gains.kd.cwiseProduct(damping_velocity) + gravity;
}

}  // namespace teleop::control
