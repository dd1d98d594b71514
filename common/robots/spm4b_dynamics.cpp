// ReducedDynamics: the 4B-SPM's reduced model on its motors, in each leg's frame (robots/spm4b.hpp,
// the class comment; the per-leg kinematics in robots/spm4b_legs.hpp).
#include <Eigen/LU>

#include "robots/spm4b.hpp"
#include "robots/spm4b_legs.hpp"

namespace teleop::robots::spm4b {
namespace {

using Vec3 = Eigen::Vector3d;
using detail::Planar;
using detail::kDistancePairs;


/// Leg i's share of L_i^T r for r on (theta_i, psi_i, eta_i), L_i = [e_i^T; G_psi_i; G_eta_i].
/// Written out: a 2 x 3 block of G copied out per call stalled the loads that followed.
inline void add_leg_force(const Sensitivity& G, int leg, const Vec3& r, Active& out) {
  for (int a = 0; a < kActive; ++a) out(a) += G(2 * leg, a) * r(1) + G(2 * leg + 1, a) * r(2);
  out(leg) += r(0);
}

}  // namespace

ReducedDynamics::ReducedDynamics(const Parameters& p, const Angles& q) : ReducedDynamics(detail::legs_at(p, q)) {}

ReducedDynamics::ReducedDynamics(const detail::Legs& legs) : legs_(legs) { evaluate(); }

void ReducedDynamics::evaluate() {
  Eigen::Matrix3d Bm;  // the distance rows of dF/dtheta (the sphere rows are zero)
  detail::constraint_blocks(legs_, A_, Bm, &distances_);
  factor_ = detail::LegElimination(A_);
  G_ = -factor_.solve_distance_rows<kActive>(Bm);
  // M = sum over points of (J_k L_i)^T (J_k L_i) = sum_i L_i^T (J_B^T J_B + J_C^T J_C) L_i.
  M_.setZero();
  for (int i = 0; i < 3; ++i) {
    const detail::Gram gb = detail::gram(legs_.B[i]), gc = detail::gram(legs_.C[i]);
    const double pp = gb.pp + gc.pp, pe = gb.pe + gc.pe, ee = gb.ee + gc.ee;
    const int psi = 2 * i, eta = 2 * i + 1;
    for (int a = 0; a < kActive; ++a) {
      // Column a of W g, W the leg's (psi, eta) Gram block; then its dot with g's columns b >= a.
      const double wp = pp * G_(psi, a) + pe * G_(eta, a), we = pe * G_(psi, a) + ee * G_(eta, a);
      for (int b = a; b < kActive; ++b) M_(b, a) += G_(psi, b) * wp + G_(eta, b) * we;  // lower triangle
    }
    M_(i, i) += gb.tt + gc.tt;
  }
  M_.triangularView<Eigen::StrictlyUpper>() = M_.transpose();  // exactly symmetric
  M_inv_ = M_.inverse();
}

Active ReducedDynamics::velocity_product(const Active& dtheta) const {
  // n = sum over points of (J_k L_i)^T (J_k s_i + w_k): w_k = (dJ_k/dt) dq_i, s = [0; -A^-1 gamma] the
  // part of ddq that ddtheta does not explain, gamma from the C points' velocities and biases.
  const Passive dx = G_ * dtheta;
  std::array<Vec3, 3> w_B, w_C, v_C_world;  // the biases in frame coordinates
  Constraints gamma;
  for (int i = 0; i < 3; ++i) {
    const double dth = dtheta(i), dp = dx(2 * i), de = dx(2 * i + 1);
    const Planar& C = legs_.C[i];
    w_B[i] = detail::knee_bias_in_frame(legs_.B[i], dth, dp);
    w_C[i] = detail::bias_in_frame(C, dth, dp, de);
    const Vec3 v_C = detail::velocity_in_frame(C, dth, dp, de);
    v_C_world[i] = detail::in_world(legs_.frame[i], v_C);
    // F = |d|^2 - const with d linear in the points: d2F/dt2 = 2 |dd/dt|^2 + 2 d . (J_d ddq + bias_d);
    // for the sphere rows d = C_i = (ux, uz, 0) in its frame.
    gamma(3 + i) = 2.0 * (v_C.squaredNorm() + C.ux * w_C[i](0) + C.uz * w_C[i](1));
  }
  for (int k = 0; k < 3; ++k) {
    const int i = kDistancePairs[k][0], j = kDistancePairs[k][1];
    gamma(k) = 2.0 * (v_C_world[i] - v_C_world[j]).squaredNorm() + distances_[k][0].dot(w_C[i]) +
               distances_[k][1].dot(w_C[j]);
  }
  const Passive s = -factor_.solve(gamma);
  Active n = Active::Zero();
  for (int i = 0; i < 3; ++i) {
    const double sp = s(2 * i), se = s(2 * i + 1);
    const Planar &B = legs_.B[i], &C = legs_.C[i];
    const Vec3 r = detail::knee_transpose_times(B, detail::knee_velocity_in_frame(B, 0.0, sp) + w_B[i]) +
                   detail::transpose_times(C, detail::velocity_in_frame(C, 0.0, sp, se) + w_C[i]);
    add_leg_force(G_, i, r, n);
  }
  return n;
}

Active ReducedDynamics::acceleration(const Active& dtheta, const Active& tau) const {
  return M_inv_ * (tau - velocity_product(dtheta));
}

double ReducedDynamics::inverse_condition_bound() const {
  return 1.0 / (A_.norm() * factor_.inverse_norm());
}

PointStack ReducedDynamics::points() const {
  PointStack P;
  for (int i = 0; i < 3; ++i) {
    P.segment<3>(3 * i) = detail::point_in_world(legs_.frame[i], legs_.B[i]);
    P.segment<3>(9 + 3 * i) = legs_.C_world[i];
  }
  return P;
}

Eigen::Matrix<double, 18, 3> ReducedDynamics::point_velocity_jacobian() const {
  // Point k of leg i: J_k L_i, columns by motor: J_k's theta column on e_i, its passive ones through G.
  Eigen::Matrix<double, 18, 3> JS;
  for (int k = 0; k < kPoints; ++k) {
    const int i = k % 3;
    const Planar& u = k < 3 ? legs_.B[i] : legs_.C[i];
    const detail::LegFrame& f = legs_.frame[i];
    const Vec3 d_psi = u.ux_p * f.E + u.uz_p * f.N, d_eta = u.ux_e * f.E + u.uz_e * f.N;
    JS.middleRows<3>(3 * k) = d_psi * G_.row(2 * i) + d_eta * G_.row(2 * i + 1);
    JS.block<3, 1>(3 * k, i) += u.uz * f.Mv;
  }
  return JS;
}

ReducedMatrix reduced_mass_matrix(const Parameters& p, const Angles& q) { return ReducedDynamics(p, q).mass_matrix(); }

Active velocity_product(const Parameters& p, const Angles& q, const Active& dtheta) {
  return ReducedDynamics(p, q).velocity_product(dtheta);
}

Active forward_dynamics(const Parameters& p, const Angles& q, const Active& dtheta, const Active& tau) {
  return ReducedDynamics(p, q).acceleration(dtheta, tau);
}

}  // namespace teleop::robots::spm4b
