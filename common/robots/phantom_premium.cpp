#include "robots/phantom_premium.hpp"

#include <cmath>
#include <numbers>

#include "robots/detail/christoffel.hpp"
#include "robots/detail/phantom_dynamics.hpp"
#include "robots/detail/planar_ik.hpp"
#include "robots/model_registry.hpp"

namespace teleop::robots::phantom_premium {
namespace {

// Coefficients of h11 = a0 + a2 cos 2q2 + a3 cos 2q3 + a4 cos q2 sin q3 and h23 = -0.5 a4 sin(q2 - q3).
struct InertiaCoefficients {
  double a0, a2, a3, a4, h22, h33;
};

InertiaCoefficients inertia_coefficients(const Parameters& p) {
  const double L1s = p.L1 * p.L1, L2s = p.L2 * p.L2, L3s = p.L3 * p.L3;
  return {
      .a0 = (0.5 * L1s + 0.125 * L2s) * p.m_a + (0.125 * L1s + 0.5 * L3s) * p.m_c,
      .a2 = 0.125 * L1s * (4.0 * p.m_a + p.m_c),
      .a3 = -0.125 * (L2s * p.m_a + 4.0 * L3s * p.m_c),
      // Seed prints 0.125 here; the point-mass kinetic energy (and Cavusoglu 2002) give 1.
      .a4 = p.L1 * (p.L2 * p.m_a + p.L3 * p.m_c),
      .h22 = L1s * (p.m_a + 0.25 * p.m_c),
      .h33 = 0.25 * L2s * p.m_a + L3s * p.m_c,
  };
}

// U = g (b2 sin q2 + b3 (1 - cos q3)).
double gravity_b2(const Parameters& p) { return p.L1 * (p.m_a + 0.5 * p.m_c) + p.l_be * p.m_be; }
double gravity_b3(const Parameters& p) { return 0.5 * p.L2 * p.m_a + p.L3 * p.m_c - p.l_df * p.m_df; }

detail::PhantomDynamicsCoefficients dynamics_coefficients(const Parameters& p) {
  const auto k = inertia_coefficients(p);
  return {.a0 = k.a0, .a2 = k.a2, .a3 = k.a3, .a4 = k.a4, .a5 = 0.0, .h22 = k.h22, .h33 = k.h33,
          .g2 = p.g * gravity_b2(p), .k2 = 0.0, .g3 = p.g * gravity_b3(p)};
}

}  // namespace

Vector3 forward_kinematics(const Parameters& p, const JointVector& q) {
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double radial = p.L1 * std::cos(q(1)) + p.L2 * std::sin(q(2));
  return {s1 * radial, p.L2 - p.L2 * std::cos(q(2)) + p.L1 * std::sin(q(1)), -p.L1 + c1 * radial};
}

TaskJacobian jacobian(const Parameters& p, const JointVector& q) {
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double radial = p.L1 * c2 + p.L2 * s3;
  TaskJacobian J(3, kDof);
  // Seed's J13 reads L1 S1 C3; d x / d q3 = L2 S1 C3 (same number only because L1 = L2).
  J << c1 * radial, -p.L1 * s1 * s2, p.L2 * s1 * c3,  //
      0.0, p.L1 * c2, p.L2 * s3,                      //
      -s1 * radial, -p.L1 * c1 * s2, p.L2 * c1 * c3;
  return J;
}

std::optional<JointVector> inverse_kinematics(const Parameters& p, const Vector3& x) {
  // Arm plane: radial distance from the joint-1 axis and height above joint 2.
  const double radial = std::hypot(x(0), x(2) + p.L1);
  const double height = x(1) - p.L2;
  const auto planar = detail::solve_planar_arm(p.L1, p.L2, radial, height);
  if (!planar) return std::nullopt;
  JointVector q(kDof);
  q << std::atan2(x(0), x(2) + p.L1), planar->q2, planar->q3;
  return detail::accept_in_box(q, p.q_min, p.q_max);
}

JointMatrix mass_matrix(const Parameters& p, const JointVector& q) {
  const auto k = inertia_coefficients(p);
  const double h11 = k.a0 + k.a2 * std::cos(2.0 * q(1)) + k.a3 * std::cos(2.0 * q(2)) +
                     k.a4 * std::cos(q(1)) * std::sin(q(2));
  const double h23 = -0.5 * k.a4 * std::sin(q(1) - q(2));
  JointMatrix H(kDof, kDof);
  H << h11, 0.0, 0.0,  //
      0.0, k.h22, h23,  //
      0.0, h23, k.h33;
  return H;
}

std::array<Eigen::Matrix3d, kDof> mass_matrix_derivatives(const Parameters& p, const JointVector& q) {
  const auto k = inertia_coefficients(p);
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double c23 = std::cos(q(1) - q(2));
  std::array<Eigen::Matrix3d, kDof> dH;
  dH[0].setZero();  // H does not depend on q1
  dH[1].setZero();
  dH[1](0, 0) = -2.0 * k.a2 * std::sin(2.0 * q(1)) - k.a4 * s2 * s3;
  dH[1](1, 2) = dH[1](2, 1) = -0.5 * k.a4 * c23;
  dH[2].setZero();
  dH[2](0, 0) = -2.0 * k.a3 * std::sin(2.0 * q(2)) + k.a4 * c2 * c3;
  dH[2](1, 2) = dH[2](2, 1) = 0.5 * k.a4 * c23;
  return dH;
}

JointMatrix coriolis_matrix(const Parameters& p, const JointVector& q, const JointVector& dq) {
  return detail::christoffel_coriolis<kDof>(mass_matrix_derivatives(p, q), dq);
}

JointVector gravity(const Parameters& p, const JointVector& q) {
  JointVector G(kDof);
  G << 0.0, p.g * gravity_b2(p) * std::cos(q(1)), p.g * gravity_b3(p) * std::sin(q(2));
  return G;
}

double potential_energy(const Parameters& p, const JointVector& q) {
  return p.g * (gravity_b2(p) * std::sin(q(1)) + gravity_b3(p) * (1.0 - std::cos(q(2))));
}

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
  f.viscous = JointVector::Constant(kDof, 2.0e-4);
  f.coulomb = JointVector::Constant(kDof, 1.0e-3);
  f.coulomb_smoothing_velocity = 0.01;
  return f;
}

RobotModelEntry model_entry() {
  return {.name = "phantom_premium",
          .summary = "PHANToM Premium 1.0, 3 joints (seed 002 Appendix A; docs/models.md)",
          .make = [] { return std::unique_ptr<RobotModel>(std::make_unique<Model>()); },
          .nominal_friction = nominal_friction};
}

}  // namespace teleop::robots::phantom_premium
