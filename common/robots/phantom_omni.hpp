#pragma once
/// PHANToM Omni (3 actuated revolute joints of 6): kinematics and identified dynamics.
///
/// Source: seed 002, appendix D (FK, Jacobian, table D.1, k1..k10 from Sansanayuth et al. 2012),
/// with the corrections listed in docs/models.md (IK rederived from FK, C rebuilt from H, joint box
/// chosen where the printed H is positive definite). Frame as printed: x lateral, y up, z towards
/// the user; the tip at q = 0 is at (0, L3 - L2, L1 - L4), not at the origin.
#include <array>
#include <optional>
#include <string_view>

#include "core/types.hpp"
#include "robots/detail/free_function_model.hpp"
#include "robots/friction.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots::phantom_omni {

inline constexpr int kDof = 3;

/// Geometric, identified dynamic and limit parameters (nominal values: seed table D.1).
/// The table's units for k1..k10 are misprinted; the consistent ones are given here.
struct Parameters {
  double L1 = 0.1333;  ///< upper-arm length [m]
  double L2 = 0.1333;  ///< forearm length [m]
  double L3 = 0.0233;  ///< vertical offset of the workspace frame [m]
  double L4 = 0.1683;  ///< depth offset of the workspace frame [m]
  double k1 = 1.798e-3;   ///< h11 constant part [kg m^2]
  double k2 = 0.864e-3;   ///< h11 cos(2 q2) coefficient [kg m^2]
  double k3 = 0.486e-3;   ///< h11 cos(2 q3) coefficient [kg m^2]
  double k4 = 2.766e-3;   ///< h11 cos q2 sin q3 coefficient, h23 = -k4/2 sin(q2 - q3) [kg m^2]
  double k5 = 0.308e-3;   ///< h12 = k5 sin q2 [kg m^2]
  double k6 = 2.526e-3;   ///< h22 [kg m^2]
  double k7 = 0.652e-3;   ///< h33 [kg m^2]
  double k8 = 164.158e-3;   ///< g2 cos q2 coefficient [N m]
  double k9 = 94.050e-3;    ///< g3 sin q3 coefficient [N m]
  double k10 = 117.294e-3;  ///< g2 spring-like term k10 (q2 - pi/2) [N m/rad]

  /// Joint box [rad]: the printed H loses positive definiteness for |q2 - q3| > ~1.19 rad, so the
  /// box keeps |q2 - q3| <= 0.95 rad (min/max eigenvalue of H ~4 %) and covers the 35 mm reference circle (docs/models.md).
  std::array<double, kDof> q_min{-0.9, -0.3, -0.45};
  std::array<double, kDof> q_max{0.9, 0.5, 0.45};
  /// Actuator torque limits [N m] (assumption: ~3.3 N peak tip force x ~0.13 m arm).
  std::array<double, kDof> tau_max{0.4, 0.4, 0.4};
};

/// Tip position [m]: x = -S1 (L2 S3 + L1 C2), y = L3 - L2 C3 + L1 S2, z = C1 (L2 S3 + L1 C2) - L4.
Vector3 forward_kinematics(const Parameters& p, const JointVector& q);
/// Positional Jacobian d(forward_kinematics)/dq, 3 x 3 [m/rad].
TaskJacobian jacobian(const Parameters& p, const JointVector& q);
/// Analytic IK, normal posture branch: arm in front of the base (L1 C2 + L2 S3 > 0) and elbow
/// angle q3 - q2 - pi/2 in (-pi, 0). @return nullopt if unreachable or outside the joint box.
std::optional<JointVector> inverse_kinematics(const Parameters& p, const Vector3& x);
/// Inertia matrix H(q) [kg m^2] as printed (k1..k7).
JointMatrix mass_matrix(const Parameters& p, const JointVector& q);
/// dH/dq_i, i = 0..2 [kg m^2/rad] (analytic; used for C and by the tests).
std::array<Eigen::Matrix3d, kDof> mass_matrix_derivatives(const Parameters& p, const JointVector& q);
/// Coriolis matrix C(q, dq) [kg m^2/s] from the Christoffel symbols of H.
JointMatrix coriolis_matrix(const Parameters& p, const JointVector& q, const JointVector& dq);
/// G(q) = (0, k8 cos q2 + k10 (q2 - pi/2), k9 sin q3) [N m].
JointVector gravity(const Parameters& p, const JointVector& q);
/// U(q) = k8 sin q2 + k10/2 ((q2 - pi/2)^2 - pi^2/4) + k9 (1 - cos q3) [J], zero at q = 0.
double potential_energy(const Parameters& p, const JointVector& q);
/// Forward dynamics ddq = H^-1 (tau - C dq - G) [rad/s^2] in closed form
/// (robots/detail/phantom_dynamics.hpp): the same numbers as the LDLT of mass_matrix against
/// coriolis_matrix and gravity, to rounding.
JointVector forward_dynamics(const Parameters& p, const JointVector& q, const JointVector& dq, const JointVector& tau);
/// Inverse dynamics tau = H ddq + C dq + G [N m] in closed form.
JointVector inverse_dynamics(const Parameters& p, const JointVector& q, const JointVector& dq, const JointVector& ddq);
/// Joint and torque limits from the parameters.
JointLimits limits(const Parameters& p);
/// Proposed joint friction for simulation (assumed values, docs/models.md).
JointFriction nominal_friction();

/// Traits binding this namespace's free functions to detail::FreeFunctionModel.
struct Device {
  using Parameters = phantom_omni::Parameters;
  static constexpr std::string_view kName = "phantom_omni";
  static constexpr int kDof = phantom_omni::kDof;
};

/// RobotModel adapter over a fixed parameter set: Model(Parameters), parameters().
using Model = detail::FreeFunctionModel<Device>;

}  // namespace teleop::robots::phantom_omni
