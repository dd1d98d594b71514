#pragma once
/// A lab's own robot: a 2-DOF planar arm (two revolute joints, parallel axes) moving in a vertical
/// plane, written as the framework's models are (common/robots/phantom_omni.hpp): a parameter struct,
/// free functions over it, and a teleop::robots::RobotModel class wrapping them.
///
/// Frame: x horizontal, y up, z out of the plane (the joint axes); gravity acts along -y. q1 is the
/// upper arm's angle from +x, q2 the forearm's angle relative to the upper arm, both counter-clockwise:
///   tip = l1 (c1, s1) + l2 (c12, s12),  c12 = cos(q1 + q2).
/// Dynamics: each link is a rigid body with its mass at distance lc from its proximal joint on the
/// link's axis and its own inertia about that centre (a uniform rod by default: lc = l/2,
/// I = m l^2 / 12). Motors, gearboxes and a handle are not modelled apart: put them in m, lc, I.
///
/// Nominal parameters: not identified on a device. They are those of a plausible lab-built
/// rehabilitation arm whose handle moves over an adult's reach in the sagittal plane: two 0.3 m
/// links (about an adult's upper arm and forearm, so the handle covers the hand's workspace), an
/// aluminium upper arm carrying the elbow motor (1.2 kg) and a lighter forearm with the handle
/// (0.8 kg). Replace them with the identified values of the lab's arm.
#include <array>
#include <optional>
#include <string_view>

#include "core/types.hpp"
#include "robots/friction.hpp"
#include "robots/model_registry.hpp"
#include "robots/robot_model.hpp"

namespace lab {

using teleop::JointMatrix;
using teleop::JointVector;
using teleop::TaskJacobian;
using teleop::Vector3;

/// The arm's joint count.
inline constexpr int kPlanarArmDof = 2;

/// Which of the two inverse-kinematics solutions the arm works on.
enum class ElbowBranch {
  down,  ///< q2 > 0: reaching in +x, the elbow lies below the shoulder-tip line
  up,    ///< q2 < 0: the mirror posture
};

/// Geometry, inertia and limits of the planar arm (nominal values: see the file's comment).
struct PlanarArmParameters {
  double l1 = 0.30;   ///< upper-arm length, shoulder axis to elbow axis [m]
  double l2 = 0.30;   ///< forearm length, elbow axis to the handle [m]
  double lc1 = 0.15;  ///< upper arm's centre of mass from the shoulder, on the link [m]
  double lc2 = 0.15;  ///< forearm's centre of mass from the elbow, on the link [m]
  double m1 = 1.2;    ///< upper-arm mass, elbow motor included [kg]
  double m2 = 0.8;    ///< forearm mass, handle included [kg]
  double i1 = 1.2 * 0.30 * 0.30 / 12.0;  ///< upper arm's inertia about its centre, z axis [kg m^2] (uniform rod)
  double i2 = 0.8 * 0.30 * 0.30 / 12.0;  ///< forearm's inertia about its centre, z axis [kg m^2] (uniform rod)
  double g = 9.81;    ///< gravitational acceleration along -y [m/s^2] (0: the arm lies flat on a table)
  /// Which inverse-kinematics branch the joint box holds.
  ElbowBranch elbow = ElbowBranch::down;

  /// Joint box [rad]: the shoulder from 86 deg below to 86 deg above horizontal; the elbow on the
  /// elbow-down branch, 0.15 rad (8.6 deg) clear of the stretched-out singularity q2 = 0 and short of
  /// folding back onto the upper arm, so that every posture in it has one IK solution on the branch.
  std::array<double, kPlanarArmDof> q_min{-1.5, 0.15};
  std::array<double, kPlanarArmDof> q_max{1.5, 2.6};
  /// Actuator limits [N m]: three times the largest gravity torque of each joint (5.3 N m at the
  /// shoulder, 1.2 N m at the elbow, arm stretched out horizontally), so that the controller keeps
  /// room to accelerate the arm and a patient's push.
  std::array<double, kPlanarArmDof> tau_max{16.0, 4.0};
};

/// Tip (handle) position [m]: (l1 c1 + l2 c12, l1 s1 + l2 s12, 0).
Vector3 forward_kinematics(const PlanarArmParameters& p, const JointVector& q);
/// Positional Jacobian d(forward_kinematics)/dq, 3 x 2 [m/rad]; its third row is zero.
TaskJacobian jacobian(const PlanarArmParameters& p, const JointVector& q);
/// Analytic IK on p.elbow's branch. x(2) must be 0 (to 1e-9 m): the arm cannot leave its plane.
/// @return q [rad], or nullopt if x is out of the plane, farther than l1 + l2, nearer than |l1 - l2|,
///         or its solution lies outside the joint box.
std::optional<JointVector> inverse_kinematics(const PlanarArmParameters& p, const Vector3& x);
/// Inertia matrix H(q) [kg m^2]: H11 = I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2),
/// H12 = I2 + m2 (lc2^2 + l1 lc2 c2), H22 = I2 + m2 lc2^2.
JointMatrix mass_matrix(const PlanarArmParameters& p, const JointVector& q);
/// dH/dq_i, i = 0, 1 [kg m^2/rad] (H depends on q2 only).
std::array<Eigen::Matrix2d, kPlanarArmDof> mass_matrix_derivatives(const PlanarArmParameters& p,
                                                                   const JointVector& q);
/// Coriolis/centrifugal matrix C(q, dq) [kg m^2/s] from the Christoffel symbols of H, so that
/// dH/dt - 2C is skew symmetric. With h = -m2 l1 lc2 s2: C = [h dq2, h (dq1 + dq2); -h dq1, 0].
JointMatrix coriolis_matrix(const PlanarArmParameters& p, const JointVector& q, const JointVector& dq);
/// G(q) = dU/dq [N m]: G1 = g ((m1 lc1 + m2 l1) c1 + m2 lc2 c12), G2 = g m2 lc2 c12.
JointVector gravity(const PlanarArmParameters& p, const JointVector& q);
/// U(q) = g ((m1 lc1 + m2 l1) s1 + m2 lc2 s12) [J]: zero with both links horizontal.
double potential_energy(const PlanarArmParameters& p, const JointVector& q);
/// Forward dynamics ddq = H^-1 (tau - C dq - G) [rad/s^2], H inverted in closed form (2 x 2).
JointVector forward_dynamics(const PlanarArmParameters& p, const JointVector& q, const JointVector& dq,
                             const JointVector& tau);
/// Joint and torque limits from the parameters.
teleop::robots::JointLimits limits(const PlanarArmParameters& p);
/// Assumed friction of the arm's geared joints for simulation (not identified): viscous 0.05 and
/// 0.03 N m s/rad, Coulomb 0.10 and 0.05 N m, smoothing 0.01 rad/s. lab_arm.yaml writes the same.
teleop::robots::JointFriction nominal_friction();

/// The planar arm behind RobotModel, over one parameter set. Immutable; no method allocates.
class PlanarArmModel final : public teleop::robots::RobotModel {
 public:
  /// The registry name, robots.<r>.model in a scenario.
  static constexpr std::string_view kName = "planar_arm";

  explicit PlanarArmModel(const PlanarArmParameters& p = {});

  std::string_view name() const override { return kName; }
  int dof() const override { return kPlanarArmDof; }
  Vector3 forward_kinematics(const JointVector& q) const override;
  TaskJacobian jacobian(const JointVector& q) const override;
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override;
  JointMatrix mass_matrix(const JointVector& q) const override;
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override;
  JointVector gravity(const JointVector& q) const override;
  double potential_energy(const JointVector& q) const override;
  const teleop::robots::JointLimits& limits() const override { return limits_; }
  /// The closed form of lab::forward_dynamics (the identity tests hold it to RobotModel's LDLT).
  JointVector forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const override;
  /// The parameters this model was built with.
  const PlanarArmParameters& parameters() const { return p_; }

 private:
  PlanarArmParameters p_;
  teleop::robots::JointLimits limits_;
};

/// The model's registry entry: "planar_arm", built with the nominal parameters, simulated by the
/// device "planar_arm_rk4" (planar_arm_rk4.hpp).
teleop::robots::RobotModelEntry planar_arm_entry();
}  // namespace lab
