#include "robots/parallel/delta4.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace teleop::robots::parallel::delta4 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Rz(a) restricted to what the legs need: rotate / un-rotate a vector about Z.
Eigen::Vector3d rotate_z(double a, const Eigen::Vector3d& v) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

int leg_offset(int n) { return kPlatform + kLegAngles * n; }

}  // namespace

Eigen::Vector3d leg_chain(const Parameters& p, const LegAngles& t) {
  const double c1 = std::cos(t[0]), s1 = std::sin(t[0]);
  const double c12 = std::cos(t[0] + t[1]), s12 = std::sin(t[0] + t[1]);
  const double c3 = std::cos(t[2]), s3 = std::sin(t[2]);
  return {p.arm_m * c1 + p.forearm_m * c12 * s3, p.forearm_m * c3, p.arm_m * s1 + p.forearm_m * s12 * s3};
}

LegJacobian leg_jacobian(const Parameters& p, const LegAngles& t) {
  const double c1 = std::cos(t[0]), s1 = std::sin(t[0]);
  const double c12 = std::cos(t[0] + t[1]), s12 = std::sin(t[0] + t[1]);
  const double c3 = std::cos(t[2]), s3 = std::sin(t[2]);
  const double e2 = p.arm_m, e3 = p.forearm_m;
  LegJacobian b;
  // Columns d/dtheta_n1, d/dtheta_n2, d/dtheta_n3 of leg_chain.
  b << -e2 * s1 - e3 * s12 * s3, -e3 * s12 * s3, e3 * c12 * c3,  //
      0.0, 0.0, -e3 * s3,                                          //
      e2 * c1 + e3 * c12 * s3, e3 * c12 * s3, e3 * s12 * c3;
  return b;
}

Eigen::Vector3d leg_target(const Parameters& p, int n, const PlatformPose& x) {
  const Eigen::Vector3d local = rotate_z(-p.leg_azimuth_rad[n], x.head<3>());
  const double phi = x[3];
  return local + Eigen::Vector3d{p.platform_radius_m * std::cos(phi) - p.base_radius_m,
                                 p.platform_radius_m * std::sin(phi), 0.0};
}

bool solve_leg(const Parameters& p, const Eigen::Vector3d& c, int sign, LegAngles& t) {
  const double e2 = p.arm_m, e3 = p.forearm_m;
  // theta_n3 from the y row (c_y = e3 cos theta_n3), positive root as in section 8.1.
  const double c3 = c.y() / e3;
  if (!(std::abs(c3) <= 1.0)) return false;
  const double s3 = std::sqrt(1.0 - c3 * c3);
  // theta_n2 from |c|^2 = e2^2 + e3^2 + 2 e2 e3 cos(theta_n2) sin(theta_n3) (section 8.1), written
  // as the planar triangle in the leg plane with sides e2 and the forearm's projection e3 s3.
  const double r3 = e3 * s3;
  const double planar2 = c.x() * c.x() + c.z() * c.z();
  if (r3 <= 0.0) return false;
  const double c2 = (planar2 - e2 * e2 - r3 * r3) / (2.0 * e2 * r3);
  if (!(std::abs(c2) <= 1.0)) return false;
  const double s2 = (sign >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - c2 * c2);
  // theta_n1: (c_x, c_z) is (e2 + r3 c2, r3 s2) turned by theta_n1.
  const double t1 = std::atan2(c.z(), c.x()) - std::atan2(r3 * s2, e2 + r3 * c2);
  t = LegAngles{std::remainder(t1, 2.0 * M_PI), std::atan2(s2, c2), std::atan2(s3, c3)};
  return true;
}

bool assemble(const Parameters& p, const PlatformPose& x, const Branch& branch, Coordinates& q) {
  Coordinates out;
  out.head<kPlatform>() = x;
  for (int n = 0; n < kLegs; ++n) {
    LegAngles t;
    if (!solve_leg(p, leg_target(p, n, x), branch[n], t)) return false;
    out.segment<kLegAngles>(leg_offset(n)) = t;
  }
  q = out;
  return true;
}

Residual loop_closure(const Parameters& p, const Coordinates& q) {
  Residual phi;
  const PlatformPose x = platform_pose(q);
  for (int n = 0; n < kLegs; ++n) {
    const LegAngles t = q.segment<kLegAngles>(leg_offset(n));
    phi.segment<3>(3 * n) = leg_target(p, n, x) - leg_chain(p, t);
  }
  return phi;
}

ConstraintMatrix constraint_matrix(const Parameters& p, const Coordinates& q) {
  ConstraintMatrix a = ConstraintMatrix::Zero();
  const double phi = q[3];
  for (int n = 0; n < kLegs; ++n) {
    const double mu = p.leg_azimuth_rad[n];
    const double cm = std::cos(mu), sm = std::sin(mu);
    // d(Rz(mu)^T P)/dP = Rz(mu)^T.
    a.block<3, 3>(3 * n, 0) << cm, sm, 0.0, -sm, cm, 0.0, 0.0, 0.0, 1.0;
    a.block<3, 1>(3 * n, 3) << -p.platform_radius_m * std::sin(phi), p.platform_radius_m * std::cos(phi), 0.0;
    a.block<3, 3>(3 * n, leg_offset(n)) = -leg_jacobian(p, q.segment<kLegAngles>(leg_offset(n)));
  }
  return a;
}

NullSpaceBasis null_space_basis(const Parameters& p, const Coordinates& q) {
  const ConstraintMatrix a = constraint_matrix(p, q);
  NullSpaceBasis s;
  s.topRows<kPlatform>().setIdentity();
  for (int n = 0; n < kLegs; ++n) {
    // A_p eta - B_n thetadot_n = 0  =>  thetadot_n = B_n^-1 A_p eta (the -(-B)^-1 of [I; -B^-1 A_p]).
    const LegJacobian b = -a.block<3, 3>(3 * n, leg_offset(n));
    const Eigen::FullPivLU<LegJacobian> lu(b);
    if (!lu.isInvertible()) {
      s.setConstant(kNaN);
      return s;
    }
    s.block<3, kPlatform>(leg_offset(n), 0) = lu.solve(a.block<3, kPlatform>(3 * n, 0));
  }
  return s;
}

double singularity_measure(const Parameters& p, const Coordinates& q) {
  double worst = 1.0;
  for (int n = 0; n < kLegs; ++n) {
    const Eigen::JacobiSVD<LegJacobian> svd(leg_jacobian(p, q.segment<kLegAngles>(leg_offset(n))));
    const Eigen::Vector3d sv = svd.singularValues();
    worst = std::min(worst, sv[0] > 0.0 ? sv[2] / sv[0] : 0.0);
  }
  return worst;
}

Eigen::Vector3d platform_velocity_from_leg(const Parameters& p, const Coordinates& q, int n,
                                           const LegAngles& dtheta, double phidot) {
  const double mu = p.leg_azimuth_rad[n];
  const Eigen::Vector3d joint_velocity =
      rotate_z(mu, leg_jacobian(p, q.segment<kLegAngles>(leg_offset(n))) * dtheta);
  // The S joint moves with the platform centre plus G phidot along Rz(phi + mu) e_y.
  const Eigen::Vector3d spin = rotate_z(mu + q[3], Eigen::Vector3d::UnitY()) * p.platform_radius_m * phidot;
  return joint_velocity - spin;
}

// ---- The (RRR)v virtual chain ---------------------------------------------------------------------

ChainPose chain_forward(const ChainParameters& c, const ChainAngles& t) {
  const double a1 = t[0], a12 = t[0] + t[1], a123 = t[0] + t[1] + t[2];
  return {c.e1_m * std::cos(a1) + c.e2_m * std::cos(a12) + c.e3_m * std::cos(a123),
          c.e1_m * std::sin(a1) + c.e2_m * std::sin(a12) + c.e3_m * std::sin(a123), a123};
}

Eigen::Matrix3d chain_jacobian(const ChainParameters& c, const ChainAngles& t) {
  const double a1 = t[0], a12 = t[0] + t[1], a123 = t[0] + t[1] + t[2];
  const double x3 = c.e3_m * std::cos(a123), z3 = c.e3_m * std::sin(a123);
  const double x2 = c.e2_m * std::cos(a12) + x3, z2 = c.e2_m * std::sin(a12) + z3;
  const double x1 = c.e1_m * std::cos(a1) + x2, z1 = c.e1_m * std::sin(a1) + z2;
  Eigen::Matrix3d j;
  j << -z1, -z2, -z3, x1, x2, x3, 1.0, 1.0, 1.0;
  return j;
}

bool chain_inverse(const ChainParameters& c, const ChainPose& x, int sign, ChainAngles& t) {
  // Wrist point: the tip minus the last link along theta_p.
  const double wx = x[0] - c.e3_m * std::cos(x[2]), wz = x[1] - c.e3_m * std::sin(x[2]);
  const double c2 = (wx * wx + wz * wz - c.e1_m * c.e1_m - c.e2_m * c.e2_m) / (2.0 * c.e1_m * c.e2_m);
  if (!(std::abs(c2) <= 1.0)) return false;
  const double s2 = (sign >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - c2 * c2);
  const double t1 = std::atan2(wz, wx) - std::atan2(c.e2_m * s2, c.e1_m + c.e2_m * c2);
  const double t2 = std::atan2(s2, c2);
  t = ChainAngles{t1, t2, std::remainder(x[2] - t1 - t2, 2.0 * M_PI)};
  return true;
}

ChainAngles chain_inverse_velocity(const ChainParameters& c, const ChainAngles& t, const ChainVelocity& v) {
  // Planar propagation in the X-Z plane; omega x r for r = (r_X, r_Z) is omega (-r_Z, r_X).
  const auto cross = [](double w, double rx, double rz) { return Eigen::Vector2d{-w * rz, w * rx}; };
  const double a12 = t[0] + t[1], a123 = a12 + t[2];
  // Tip {p} -> joint 3 {3}: omega_3 = omega_p - t3dot (unknown), v_3 = v_p + omega_p x P_{p,3}.
  const Eigen::Vector2d v3 =
      Eigen::Vector2d{v[0], v[1]} + cross(v[2], -c.e3_m * std::cos(a123), -c.e3_m * std::sin(a123));
  // {3} -> {2} -> base: v_3 must equal omega_2 x P_{2->3} + omega_1 x P_{1->2} with the base fixed,
  // omega_1 = t1dot, omega_2 = t1dot + t2dot. Dotting with the second link's direction removes
  // omega_2 and leaves t1dot e1 sin t2 (eq. 5.42's csc t2); its normal gives omega_2.
  const Eigen::Vector2d u2{std::cos(a12), std::sin(a12)};
  const Eigen::Vector2d n2{-u2.y(), u2.x()};
  const double s2 = std::sin(t[1]), c2 = std::cos(t[1]);
  const double t1dot = v3.dot(u2) / (c.e1_m * s2);
  // Normal component: v3 . n2 = t1dot e1 cos t2 + omega_2 e2.
  const double omega2 = (v3.dot(n2) - t1dot * c.e1_m * c2) / c.e2_m;
  const double t2dot = omega2 - t1dot;
  return {t1dot, t2dot, v[2] - omega2};
}

double chain_singularity_measure(const ChainAngles& t) { return std::abs(std::sin(t[1])); }

PlatformPose platform_pose_from_chain(const ChainParameters& c, const ChainAngles& t) {
  const ChainPose x = chain_forward(c, t);
  return {c.base_m.x() + x[0], c.base_m.y(), c.base_m.z() + x[1], 0.0};
}

PlatformVelocity platform_velocity_from_chain(const ChainVelocity& v) { return {v[0], 0.0, v[1], 0.0}; }

}  // namespace teleop::robots::parallel::delta4
