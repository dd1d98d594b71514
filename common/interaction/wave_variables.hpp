#pragma once
/// The wave transforms of Niemeyer & Slotine (1991, "Stable adaptive teleoperation", IEEE J. Oceanic
/// Eng. 16(1); 2004, "Telemanipulation with time delays", IJRR 23(9)), with a characteristic
/// impedance b [N s/m]: the channel carries waves instead of velocities and forces, and a constant
/// delay T on both waves leaves it passive, whatever T (docs/bilateral.md, "Passivity"). DDS-free;
/// the architecture wave_variables (wave_ports.cpp) runs them over DDS.
///
/// Variables and signs (the papers' convention, on each axis):
///   - xdot_m, F_m at the master's end: F_m is the force the master applies to the channel, so the
///     force rendered on the master's handle is -F_m; F_m . xdot_m is the power into the channel.
///   - xdot_sd, F_s at the slave's end: xdot_sd is the velocity the channel commands the slave, F_s
///     the force the channel's end applies to the slave (the slave controller's force on it); F_s .
///     xdot_sd is the power out of the channel.
///   - u, the forward wave (master to slave), v, the returning wave, both [sqrt(W)] = [sqrt(N m/s)]:
///     u = (b xdot + F) / sqrt(2b),  v = (b xdot - F) / sqrt(2b),  so  F . xdot = (|u|^2 - |v|^2) / 2.
/// Master: sends u_m = (b xdot_m + F_m) / sqrt(2b) with F_m = b xdot_m - sqrt(2b) v_m (v_m received).
/// Slave:  xdot_sd = (sqrt(2b) u_s - F_s) / b (u_s received), sends v_s = (b xdot_sd - F_s) / sqrt(2b).
/// With u_s(t) = u_m(t - T) and v_m(t) = v_s(t - T) the energy into the channel,
///   E_in(t) = integral of (|u_m|^2 - |v_m|^2) / 2 + (|v_s|^2 - |u_s|^2) / 2,
/// is the energy of the waves in flight, integral over [t - T, t] of (|u_m|^2 + |v_s|^2) / 2 >= 0.
#include "core/types.hpp"

namespace teleop::interaction::wave {

/// The master's end for one sample: the force on the channel and the wave it sends.
struct MasterEnd {
  Vector3 force_n;  ///< F_m, the master's force on the channel [N]; the handle is rendered -F_m
  Vector3 u;        ///< u_m, sent to the slave [sqrt(W)]
};

/// The slave's end for one sample: the velocity it commands and the wave it sends back.
struct SlaveEnd {
  Vector3 velocity_m_s;  ///< xdot_sd, the slave's commanded velocity [m/s]
  Vector3 force_n;       ///< F_s, the channel's force on the slave [N] (as given, or as solved)
  Vector3 v;             ///< v_s, sent back to the master [sqrt(W)]
};

/// The master's transform: from its velocity `xdot_m` [m/s] and the wave `v_received` [sqrt(W)],
/// F_m = b xdot_m - sqrt(2b) v_m and u_m = (b xdot_m + F_m) / sqrt(2b). `b` [N s/m] > 0.
MasterEnd master_transform(double b, const Vector3& xdot_m, const Vector3& v_received);

/// The slave's transform with the force `force_s` [N] known: xdot_sd = (sqrt(2b) u_s - F_s) / b and
/// v_s = (b xdot_sd - F_s) / sqrt(2b).
SlaveEnd slave_transform(double b, const Vector3& u_received, const Vector3& force_s);

/// The slave's transform when its force depends on the velocity it commands, F_s = f0 + kd xdot_sd
/// (a PD velocity tracker: f0 = kp (x_sd - x_s) - kd xdot_s, kd [N s/m] >= 0): the algebraic loop
/// solved, F_s = (kd sqrt(2b) u_s + b f0) / (b + kd), then slave_transform().
SlaveEnd slave_transform_affine(double b, const Vector3& u_received, const Vector3& f0_n, double kd_n_s_per_m);

/// The power the waves (u, v) carry forward across a point [W]: (|u|^2 - |v|^2) / 2.
double power_w(const Vector3& u, const Vector3& v);

}  // namespace teleop::interaction::wave
