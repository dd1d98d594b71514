#include "planar_arm.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "planar_arm_rk4.hpp"

namespace lab {
namespace {

/// Mass-weighted lever arms [kg m]: the shoulder's of both links, and the forearm's.
struct LeverArms {
  double shoulder;  ///< m1 lc1 + m2 l1
  double forearm;   ///< m2 lc2
};
LeverArms lever_arms(const PlanarArmParameters& p) { return {p.m1 * p.lc1 + p.m2 * p.l1, p.m2 * p.lc2}; }

/// -m2 l1 lc2 sin q2 [kg m^2]: the one coefficient of dH/dq2 (and of C).
double coupling_rate(const PlanarArmParameters& p, const JointVector& q) { return -p.m2 * p.l1 * p.lc2 * std::sin(q(1)); }

/// Joint angle wrapped into (-pi, pi] [rad].
double wrapped(double angle) {
  return std::remainder(angle, 2.0 * std::numbers::pi);
}

}  // namespace

Vector3 forward_kinematics(const PlanarArmParameters& p, const JointVector& q) {
  const double q12 = q(0) + q(1);
  return {p.l1 * std::cos(q(0)) + p.l2 * std::cos(q12), p.l1 * std::sin(q(0)) + p.l2 * std::sin(q12), 0.0};
}

TaskJacobian jacobian(const PlanarArmParameters& p, const JointVector& q) {
  const double q12 = q(0) + q(1);
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s12 = std::sin(q12), c12 = std::cos(q12);
  TaskJacobian J(3, kPlanarArmDof);
  J << -p.l1 * s1 - p.l2 * s12, -p.l2 * s12,  //
      p.l1 * c1 + p.l2 * c12, p.l2 * c12,     //
      0.0, 0.0;
  return J;
}

std::optional<JointVector> inverse_kinematics(const PlanarArmParameters& p, const Vector3& x) {
  constexpr double kPlaneTolerance = 1e-9;     // [m]: round-off of a tip computed by forward_kinematics
  constexpr double kBoundaryTolerance = 1e-12;  // of cos q2 at the workspace's rims
  constexpr double kBoxTolerance = 1e-9;        // [rad]: round-off of IK at a face of the joint box
  const double r2 = x(0) * x(0) + x(1) * x(1);
  if (std::abs(x(2)) > kPlaneTolerance || r2 < kPlaneTolerance * kPlaneTolerance) return std::nullopt;  // q1 undefined at r = 0
  double c2 = (r2 - p.l1 * p.l1 - p.l2 * p.l2) / (2.0 * p.l1 * p.l2);
  if (std::abs(c2) > 1.0 + kBoundaryTolerance) return std::nullopt;
  c2 = std::clamp(c2, -1.0, 1.0);
  const double sign = p.elbow == ElbowBranch::down ? 1.0 : -1.0;
  const double q2 = sign * std::acos(c2);
  const double q1 = wrapped(std::atan2(x(1), x(0)) - std::atan2(p.l2 * std::sin(q2), p.l1 + p.l2 * c2));
  JointVector q(kPlanarArmDof);
  q << q1, q2;
  for (int i = 0; i < kPlanarArmDof; ++i) {
    if (!(q(i) >= p.q_min[i] - kBoxTolerance && q(i) <= p.q_max[i] + kBoxTolerance)) return std::nullopt;
    q(i) = std::clamp(q(i), p.q_min[i], p.q_max[i]);
  }
  return q;
}

JointMatrix mass_matrix(const PlanarArmParameters& p, const JointVector& q) {
  const double c2 = std::cos(q(1));
  const double h22 = p.i2 + p.m2 * p.lc2 * p.lc2;
  const double h12 = h22 + p.m2 * p.l1 * p.lc2 * c2;
  const double h11 = p.i1 + p.m1 * p.lc1 * p.lc1 + p.m2 * p.l1 * p.l1 + h22 + 2.0 * p.m2 * p.l1 * p.lc2 * c2;
  JointMatrix H(kPlanarArmDof, kPlanarArmDof);
  H << h11, h12,  //
      h12, h22;
  return H;
}

std::array<Eigen::Matrix2d, kPlanarArmDof> mass_matrix_derivatives(const PlanarArmParameters& p,
                                                                   const JointVector& q) {
  const double h = coupling_rate(p, q);
  std::array<Eigen::Matrix2d, kPlanarArmDof> dH;
  dH[0].setZero();  // H does not depend on q1: the shoulder's rotation moves the whole arm rigidly
  dH[1] << 2.0 * h, h,  //
      h, 0.0;
  return dH;
}

JointMatrix coriolis_matrix(const PlanarArmParameters& p, const JointVector& q, const JointVector& dq) {
  // C_kj = sum_i Gamma_kji dq_i, Gamma_kji = (dH_kj/dq_i + dH_ki/dq_j - dH_ij/dq_k) / 2: the choice
  // that makes dH/dt - 2C skew symmetric (what passivity-based laws rely on).
  const auto dH = mass_matrix_derivatives(p, q);
  JointMatrix C = JointMatrix::Zero(kPlanarArmDof, kPlanarArmDof);
  for (int k = 0; k < kPlanarArmDof; ++k)
    for (int j = 0; j < kPlanarArmDof; ++j)
      for (int i = 0; i < kPlanarArmDof; ++i)
        C(k, j) += 0.5 * (dH[i](k, j) + dH[j](k, i) - dH[k](i, j)) * dq(i);
  return C;
}

JointVector gravity(const PlanarArmParameters& p, const JointVector& q) {
  const auto arms = lever_arms(p);
  const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
  JointVector G(kPlanarArmDof);
  G << p.g * (arms.shoulder * c1 + arms.forearm * c12), p.g * arms.forearm * c12;
  return G;
}

double potential_energy(const PlanarArmParameters& p, const JointVector& q) {
  const auto arms = lever_arms(p);
  return p.g * (arms.shoulder * std::sin(q(0)) + arms.forearm * std::sin(q(0) + q(1)));
}

JointVector forward_dynamics(const PlanarArmParameters& p, const JointVector& q, const JointVector& dq,
                             const JointVector& tau) {
  const JointMatrix H = mass_matrix(p, q);
  // C dq without forming C: with h = -m2 l1 lc2 s2, C dq = (h (2 dq1 + dq2) dq2, -h dq1^2).
  const double h = coupling_rate(p, q);
  const JointVector G = gravity(p, q);
  const double r1 = tau(0) - h * (2.0 * dq(0) + dq(1)) * dq(1) - G(0);
  const double r2 = tau(1) + h * dq(0) * dq(0) - G(1);
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(0, 1);  // > 0: H is positive definite
  JointVector ddq(kPlanarArmDof);
  ddq << (H(1, 1) * r1 - H(0, 1) * r2) / det, (H(0, 0) * r2 - H(0, 1) * r1) / det;
  return ddq;
}

teleop::robots::JointLimits limits(const PlanarArmParameters& p) {
  teleop::robots::JointLimits l{JointVector(kPlanarArmDof), JointVector(kPlanarArmDof), JointVector(kPlanarArmDof)};
  for (int i = 0; i < kPlanarArmDof; ++i) {
    l.q_min(i) = p.q_min[i];
    l.q_max(i) = p.q_max[i];
    l.tau_max(i) = p.tau_max[i];
  }
  return l;
}

teleop::robots::JointFriction nominal_friction() {
  teleop::robots::JointFriction f;
  f.viscous = JointVector::Zero(kPlanarArmDof);
  f.viscous << 0.05, 0.03;
  f.coulomb = JointVector::Zero(kPlanarArmDof);
  f.coulomb << 0.10, 0.05;
  f.coulomb_smoothing_velocity = 0.01;
  return f;
}

PlanarArmModel::PlanarArmModel(const PlanarArmParameters& p) : p_(p), limits_(lab::limits(p)) {}

Vector3 PlanarArmModel::forward_kinematics(const JointVector& q) const {
  check_size(q, "q");
  return lab::forward_kinematics(p_, q);
}
TaskJacobian PlanarArmModel::jacobian(const JointVector& q) const {
  check_size(q, "q");
  return lab::jacobian(p_, q);
}
std::optional<JointVector> PlanarArmModel::inverse_kinematics(const Vector3& x) const {
  return lab::inverse_kinematics(p_, x);
}
JointMatrix PlanarArmModel::mass_matrix(const JointVector& q) const {
  check_size(q, "q");
  return lab::mass_matrix(p_, q);
}
JointMatrix PlanarArmModel::coriolis_matrix(const JointVector& q, const JointVector& dq) const {
  check_size(q, "q");
  check_size(dq, "dq");
  return lab::coriolis_matrix(p_, q, dq);
}
JointVector PlanarArmModel::gravity(const JointVector& q) const {
  check_size(q, "q");
  return lab::gravity(p_, q);
}
double PlanarArmModel::potential_energy(const JointVector& q) const {
  check_size(q, "q");
  return lab::potential_energy(p_, q);
}
JointVector PlanarArmModel::forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const {
  check_size(q, "q");
  check_size(dq, "dq");
  check_size(tau, "tau");
  return lab::forward_dynamics(p_, q, dq, tau);
}

teleop::robots::RobotModelEntry planar_arm_entry() {
  return {.name = std::string(PlanarArmModel::kName),
          .summary = "a lab's 2-DOF planar arm in a vertical plane, l1 = l2 = 0.3 m (assumed, not identified: "
                     "examples/lab_plugin/planar_arm.hpp)",
          .make = [] { return std::unique_ptr<teleop::robots::RobotModel>(std::make_unique<PlanarArmModel>()); },
          .device = std::string(kPlanarArmRk4Name),
          .nominal_friction = nominal_friction};
}

}  // namespace lab
