#pragma once
/// The 4B-SPM's per-leg kinematics in the leg's own frame (E, N, Mv), shared by the kinematics
/// (spm4b.cpp) and the reduced dynamics (spm4b_dynamics.cpp); inline, as the step calls them ~100
/// times. Private to the library: the public API is robots/spm4b.hpp.
///
/// The frame is orthonormal, so a leg point's velocity and acceleration may be kept in its
/// coordinates (e, n, m) and dotted there. Point u = ux E + uz N of leg i moves with
/// (theta_i, psi_i, eta_i) as J = [0 ux_p ux_e; 0 uz_p uz_e; uz 0 0] (rows e, n, m), because
/// dN/dtheta = Mv and E is fixed.
#include <Eigen/Core>
#include <array>

#include "robots/spm4b.hpp"

namespace teleop::robots::spm4b::detail {

/// (i, j) of the three distance constraints |C_i - C_j|^2 - h^2, in the seed's order (rows 0..2 of F).
inline constexpr std::array<std::array<int, 2>, 3> kDistancePairs{{{0, 1}, {2, 1}, {2, 0}}};

/// The world vector with coordinates v = (e, n, m) in frame f.
inline Eigen::Vector3d in_world(const LegFrame& f, const Eigen::Vector3d& v) {
  return v(0) * f.E + v(1) * f.N + v(2) * f.Mv;
}

/// The point itself [m].
inline Eigen::Vector3d point_in_world(const LegFrame& f, const Planar& u) { return u.ux * f.E + u.uz * f.N; }

/// J (dtheta, dpsi, deta) in frame coordinates [m/s].
inline Eigen::Vector3d velocity_in_frame(const Planar& u, double dth, double dp, double de) {
  return {u.ux_p * dp + u.ux_e * de, u.uz_p * dp + u.uz_e * de, u.uz * dth};
}

/// The velocity-product part of the point's acceleration, (dJ/dt) (dtheta, dpsi, deta), in frame
/// coordinates [m/s^2]: the planar second derivatives, plus the frame's turn (dN/dtheta = Mv,
/// dMv/dtheta = -N).
inline Eigen::Vector3d bias_in_frame(const Planar& u, double dth, double dp, double de) {
  const double ax = u.ux_pp * dp * dp + 2.0 * u.ux_pe * dp * de + u.ux_ee * de * de;
  const double az = u.uz_pp * dp * dp + 2.0 * u.uz_pe * dp * de + u.uz_ee * de * de;
  return {ax, az - u.uz * dth * dth, 2.0 * dth * (u.uz_p * dp + u.uz_e * de)};
}

/// J^T a for a in frame coordinates: the generalised force on (theta_i, psi_i, eta_i).
inline Eigen::Vector3d transpose_times(const Planar& u, const Eigen::Vector3d& a) {
  return {u.uz * a(2), u.ux_p * a(0) + u.uz_p * a(1), u.ux_e * a(0) + u.uz_e * a(1)};
}

/// The knee B_i moves with (theta_i, psi_i) only (planar_B's eta partials are zero): the same three
/// functions without the terms that vanish, as the dynamics evaluates them at every stage.
inline Eigen::Vector3d knee_velocity_in_frame(const Planar& u, double dth, double dp) {
  return {u.ux_p * dp, u.uz_p * dp, u.uz * dth};
}
inline Eigen::Vector3d knee_bias_in_frame(const Planar& u, double dth, double dp) {
  return {u.ux_pp * dp * dp, u.uz_pp * dp * dp - u.uz * dth * dth, 2.0 * dth * u.uz_p * dp};
}
inline Eigen::Vector3d knee_transpose_times(const Planar& u, const Eigen::Vector3d& a) {
  return {u.uz * a(2), u.ux_p * a(0) + u.uz_p * a(1), 0.0};
}

/// J^T J of a point: (theta, theta) = uz^2, and the (psi, eta) block; theta and the passive angles
/// are orthogonal (Mv is normal to the leg plane).
struct Gram {
  double tt, pp, pe, ee;
};
inline Gram gram(const Planar& u) {
  return {u.uz * u.uz, u.ux_p * u.ux_p + u.uz_p * u.uz_p, u.ux_p * u.ux_e + u.uz_p * u.uz_e,
          u.ux_e * u.ux_e + u.uz_e * u.uz_e};
}

}  // namespace teleop::robots::spm4b::detail
