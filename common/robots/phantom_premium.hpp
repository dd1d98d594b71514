#pragma once
/// PHANToM Premium 1.0 (3 actuated revolute joints): kinematics and point-mass dynamics.
///
/// Source: seed 002, appendix C (DH table C.1, FK C.2, dynamic model and table C.2), with the
/// corrections listed in docs/models.md (h11 coefficient, counterweight offsets, Jacobian J13,
/// C rebuilt from H). Frame: x lateral, y up, z towards the user; origin at the tip for q = 0.
/// Gravity acts along -y.
///
/// Dynamics: two point masses in the arm plane (rotated about the vertical axis by q1),
///   m_a at L1 u1 + 0.5 L2 u2,   m_c at 0.5 L1 u1 + L3 u2,
/// with u1 = (cos q2, sin q2) and u2 = (sin q3, -cos q3) in (radial, vertical) coordinates, plus two
/// counterweights that enter only the potential energy (as printed):
///   m_be at l_be along u1 (l_be < 0: behind joint 2), m_df at -l_df u2 (above joint 3).
#include <array>
#include <optional>
#include <string_view>

#include "core/types.hpp"
#include "robots/detail/free_function_model.hpp"
#include "robots/friction.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots::phantom_premium {

inline constexpr int kDof = 3;

/// Geometric, inertial and limit parameters (nominal values: seed table C.2, corrected).
struct Parameters {
  double L1 = 0.1397;   ///< upper-arm length, joint-2 axis to joint-3 axis [m]
  double L2 = 0.1397;   ///< forearm length, joint-3 axis to tip [m]
  double L3 = 0.0325;   ///< offset of m_c along u2 from the joint-3 axis [m]
  /// Offset of m_be's centre along u1 from the joint-2 axis [m]. Cavusoglu et al. 2002 l5 = -0.0368
  /// (behind the axis); the seed prints "L4 = 0.368" (misplaced decimal and sign).
  double l_be = -0.0368;
  /// Offset of m_df's centre along -u2 from the joint-3 axis [m]. Cavusoglu l6 = 0.0527; the seed
  /// prints it as "L5" and names it L6 in g3.
  double l_df = 0.0527;
  double m_a = 0.0175;   ///< forearm point mass [kg]
  double m_c = 0.0104;   ///< upper-arm / parallelogram point mass [kg]
  double m_be = 0.0214;  ///< counterweight of link be (gravity only) [kg]
  double m_df = 0.1106;  ///< counterweight of link df (gravity only) [kg]
  double g = 9.81;       ///< gravitational acceleration [m/s^2] (0 disables gravity)

  /// Joint box [rad]; chosen so that the IK branch is unique, |q3 - q2| <= 1.1 rad keeps J away
  /// from the elbow singularity (|det J| ~ cos(q2 - q3)) and H is SPD with min/max eigenvalue
  /// >= 2 % (docs/models.md); covers the 35 mm reference circle around the home tip.
  std::array<double, kDof> q_min{-1.0, -0.4, -0.5};
  std::array<double, kDof> q_max{1.0, 0.6, 0.7};
  /// Actuator torque limits [N m] (assumption: ~8.5 N peak tip force x ~0.14 m arm).
  std::array<double, kDof> tau_max{1.0, 1.0, 1.0};
};

/// Tip position [m]: x = S1 (L1 C2 + L2 S3), y = L2 - L2 C3 + L1 S2, z = -L1 + C1 (L1 C2 + L2 S3).
Vector3 forward_kinematics(const Parameters& p, const JointVector& q);
/// Positional Jacobian d(forward_kinematics)/dq, 3 x 3 [m/rad].
TaskJacobian jacobian(const Parameters& p, const JointVector& q);
/// Analytic IK, normal posture branch: arm in front of the base (L1 C2 + L2 S3 > 0) and elbow
/// angle q3 - q2 - pi/2 in (-pi, 0). @return nullopt if unreachable or outside the joint box.
std::optional<JointVector> inverse_kinematics(const Parameters& p, const Vector3& x);
/// Inertia matrix H(q) [kg m^2].
JointMatrix mass_matrix(const Parameters& p, const JointVector& q);
/// dH/dq_i, i = 0..2 [kg m^2/rad] (analytic; used for C and by the tests).
std::array<Eigen::Matrix3d, kDof> mass_matrix_derivatives(const Parameters& p, const JointVector& q);
/// Coriolis matrix C(q, dq) [kg m^2/s] from the Christoffel symbols of H.
JointMatrix coriolis_matrix(const Parameters& p, const JointVector& q, const JointVector& dq);
/// Gravity torque G(q) = dU/dq [N m].
JointVector gravity(const Parameters& p, const JointVector& q);
/// Potential energy U(q) [J], zero at q = 0.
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
  using Parameters = phantom_premium::Parameters;
  static constexpr std::string_view kName = "phantom_premium";
  static constexpr int kDof = phantom_premium::kDof;
};

/// RobotModel adapter over a fixed parameter set: Model(Parameters), parameters().
using Model = detail::FreeFunctionModel<Device>;

}  // namespace teleop::robots::phantom_premium
