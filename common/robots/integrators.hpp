#pragma once
/// Fixed-step integrators for second-order joint-space systems, kept apart from the models.
///
/// State x = [q; dq]; the caller supplies the acceleration ddq = a(q, dq) [rad/s^2] as any callable
/// `JointVector(const JointVector& q, const JointVector& dq)`. Templates, so no std::function and
/// no heap allocation on the hot path.
#include "core/types.hpp"

namespace teleop::robots {

/// Joint-space state.
struct JointState {
  JointVector q;   ///< positions [rad]
  JointVector dq;  ///< velocities [rad/s]
};

/// One classical Runge-Kutta 4 step of dq/dt = v, dv/dt = a(q, v) over dt_s [s].
template <class Accel>
JointState rk4_step(const JointState& x, double dt_s, Accel&& a) {
  const double h = dt_s;
  const JointVector k1q = x.dq;
  const JointVector k1v = a(x.q, x.dq);
  const JointVector q2 = x.q + 0.5 * h * k1q, v2 = x.dq + 0.5 * h * k1v;
  const JointVector k2q = v2;
  const JointVector k2v = a(q2, v2);
  const JointVector q3 = x.q + 0.5 * h * k2q, v3 = x.dq + 0.5 * h * k2v;
  const JointVector k3q = v3;
  const JointVector k3v = a(q3, v3);
  const JointVector q4 = x.q + h * k3q, v4 = x.dq + h * k3v;
  const JointVector k4q = v4;
  const JointVector k4v = a(q4, v4);
  return {x.q + (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q),
          x.dq + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)};
}

/// One semi-implicit (symplectic) Euler step: dq+ = dq + dt a(q, dq), q+ = q + dt dq+.
/// First order, but with bounded energy error on conservative systems; cheap baseline.
template <class Accel>
JointState semi_implicit_euler_step(const JointState& x, double dt_s, Accel&& a) {
  JointState next;
  next.dq = x.dq + dt_s * a(x.q, x.dq);
  next.q = x.q + dt_s * next.dq;
  return next;
}

}  // namespace teleop::robots
