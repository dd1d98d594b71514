#pragma once
/// Computed torque (inverse dynamics) control in joint space, seed 000's named future work:
///   tau = H(q) (ddqd + Kp (qd - q) + Kd (dqd - dq)) + C(q, dq) dq + G(q).
/// With an exact model the joint errors e = qd - q obey e'' + Kd e' + Kp e = 0, decoupled and
/// linear, whatever the posture; saturation and model error are what break that.
#include "core/types.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

/// Diagonal gains of the error dynamics, size dof.
struct ComputedTorqueGains {
  JointVector kp;  ///< [1/s^2] > 0
  JointVector kd;  ///< [1/s] >= 0
};

/// x = w t_s > 0 with (1 + x) e^-x = band: the critically damped error e(t) = e0 (1 + w t) e^(-w t) of
/// a step (e' (0) = 0) enters +/-band e0 for good at t_s = x / w (4.7439 for band = 0.05).
/// Newton's method, kept inside a bracket by bisection; relative accuracy ~1e-15.
/// @throws std::invalid_argument if band is not in (0, 1)
double critically_damped_settling_factor(double band);

/// Kp = w^2, Kd = 2 w on every joint, w = critically_damped_settling_factor(band) / ts: a step of the
/// reference settles into +/-band in exactly ts [s] (exact model, no saturation).
/// @throws std::invalid_argument if ts <= 0, band not in (0, 1) or dof not in [1, kMaxJoints]
ComputedTorqueGains critically_damped_gains(int dof, double ts, double band = 0.05);

/// The law above [N m], unsaturated (the caller clamps to the actuator limits). Does not allocate.
/// @param ddqd  reference acceleration [rad/s^2]
inline JointVector computed_torque(const robots::RobotModel& model, const ComputedTorqueGains& g, const JointVector& q,
                                   const JointVector& dq, const JointVector& qd, const JointVector& dqd,
                                   const JointVector& ddqd) {
  const JointVector v = ddqd + g.kp.cwiseProduct(qd - q) + g.kd.cwiseProduct(dqd - dq);
  return model.inverse_dynamics(q, dq, v);  // H v + C dq + G
}

}  // namespace teleop::control
