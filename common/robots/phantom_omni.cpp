#include "robots/phantom_omni.hpp"

#include <cmath>
#include <numbers>

#include "robots/detail/christoffel.hpp"
#include "robots/detail/phantom_dynamics.hpp"
#include "robots/detail/planar_ik.hpp"
#include "robots/model_registry.hpp"

namespace teleop::robots::phantom_omni {

Vector3 forward_kinematics(const Parameters& p, const JointVector& q) {
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double radial = p.L2 * std::sin(q(2)) + p.L1 * std::cos(q(1));
  return {-s1 * radial, p.L3 - p.L2 * std::cos(q(2)) + p.L1 * std::sin(q(1)), c1 * radial - p.L4};
}

TaskJacobian jacobian(const Parameters& p, const JointVector& q) {
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double radial = p.L2 * s3 + p.L1 * c2;
  TaskJacobian J(3, kDof);
  J << -c1 * radial, p.L1 * s1 * s2, -p.L2 * s1 * c3,  //
      0.0, p.L1 * c2, p.L2 * s3,                       //
      -s1 * radial, -p.L1 * c1 * s2, p.L2 * c1 * c3;
  return J;
}

std::optional<JointVector> inverse_kinematics(const Parameters& p, const Vector3& x) {
  // Seed: theta1 = -atan(x / (y + L4)); from the FK it is atan2(-x, z + L4).
  const double radial = std::hypot(x(0), x(2) + p.L4);
  const double height = x(1) - p.L3;
  const auto planar = detail::solve_planar_arm(p.L1, p.L2, radial, height);
  if (!planar) return std::nullopt;
  JointVector q(kDof);
  q << std::atan2(-x(0), x(2) + p.L4), planar->q2, planar->q3;
  return detail::accept_in_box(q, p.q_min, p.q_max);
}

JointMatrix mass_matrix(const Parameters& p, const JointVector& q) {
  const double h11 = p.k1 + p.k2 * std::cos(2.0 * q(1)) + p.k3 * std::cos(2.0 * q(2)) +
                     p.k4 * std::cos(q(1)) * std::sin(q(2));
  const double h12 = p.k5 * std::sin(q(1));
  const double h23 = -0.5 * p.k4 * std::sin(q(1) - q(2));
  JointMatrix H(kDof, kDof);
  H << h11, h12, 0.0,  //
      h12, p.k6, h23,  //
      0.0, h23, p.k7;
  return H;
}

std::array<Eigen::Matrix3d, kDof> mass_matrix_derivatives(const Parameters& p, const JointVector& q) {
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double c23 = std::cos(q(1) - q(2));
  std::array<Eigen::Matrix3d, kDof> dH;
  dH[0].setZero();  // H does not depend on q1
  dH[1].setZero();
  dH[1](0, 0) = -2.0 * p.k2 * std::sin(2.0 * q(1)) - p.k4 * s2 * s3;
  dH[1](0, 1) = dH[1](1, 0) = p.k5 * c2;
  dH[1](1, 2) = dH[1](2, 1) = -0.5 * p.k4 * c23;
  dH[2].setZero();
  dH[2](0, 0) = -2.0 * p.k3 * std::sin(2.0 * q(2)) + p.k4 * c2 * c3;
  dH[2](1, 2) = dH[2](2, 1) = 0.5 * p.k4 * c23;
  return dH;
}

JointMatrix coriolis_matrix(const Parameters& p, const JointVector& q, const JointVector& dq) {
  return detail::christoffel_coriolis<kDof>(mass_matrix_derivatives(p, q), dq);
}

JointVector gravity(const Parameters& p, const JointVector& q) {
  JointVector G(kDof);
  G << 0.0, p.k8 * std::cos(q(1)) + p.k10 * (q(1) - 0.5 * std::numbers::pi), p.k9 * std::sin(q(2));
  return G;
}

double potential_energy(const Parameters& p, const JointVector& q) {
  constexpr double half_pi = 0.5 * std::numbers::pi;
  const double d2 = q(1) - half_pi;
  return p.k8 * std::sin(q(1)) + 0.5 * p.k10 * (d2 * d2 - half_pi * half_pi) +
         p.k9 * (1.0 - std::cos(q(2)));
}

namespace {
detail::PhantomDynamicsCoefficients dynamics_coefficients(const Parameters& p) {
  return {.a0 = p.k1, .a2 = p.k2, .a3 = p.k3, .a4 = p.k4, .a5 = p.k5, .h22 = p.k6, .h33 = p.k7,
          .g2 = p.k8, .k2 = p.k10, .g3 = p.k9};
}
}  // namespace

JointVector forward_dynamics(const Parameters& p, const JointVector& q, const JointVector& dq, const JointVector& tau) {
  return detail::phantom_forward_dynamics(dynamics_coefficients(p), q, dq, tau);
}

JointVector inverse_dynamics(const Parameters& p, const JointVector& q, const JointVector& dq, const JointVector& ddq) {
  return detail::phantom_inverse_dynamics(dynamics_coefficients(p), q, dq, ddq);
}

JointLimits limits(const Parameters& p) {
  return detail::limits_from_arrays(p.q_min, p.q_max, p.tau_max);
}

JointFriction nominal_friction() {
  JointFriction f;
  f.viscous = JointVector::Constant(kDof, 5.0e-4);
  f.coulomb = JointVector::Constant(kDof, 2.5e-3);
  f.coulomb_smoothing_velocity = 0.01;
  return f;
}

RobotModelEntry model_entry() {
  return {.name = "phantom_omni",
          .summary = "PHANToM Omni, 3 joints (seed 002 Appendix A; docs/models.md)",
          .make = [] { return std::unique_ptr<RobotModel>(std::make_unique<Model>()); },
          .nominal_friction = nominal_friction};
}

}  // namespace teleop::robots::phantom_omni
