#pragma once
/// Runtime-polymorphic robot model: services pick the device by name from configuration.
///
/// Every model obeys the Euler-Lagrange form  H(q) ddq + C(q, dq) dq + G(q) = tau  with H symmetric
/// positive definite inside limits(), C built from H by Christoffel symbols (so dH/dt - 2C is skew
/// symmetric) and G = dU/dq for the potential energy U. Models are immutable after construction:
/// const, thread-compatible, and no method allocates on the heap (fixed-capacity Eigen types).
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace teleop::robots {

/// |det J(q)| [m^3/rad^3] below which RobotModel::joint_rates() declares J singular: 1e-12, about
/// 1e-9 of the PHANToMs' |det J| ~ 1e-3 m^3 away from their singularities (arms of ~0.13-0.2 m).
inline constexpr double kJointRatesDetTolerance = 1e-12;

/// Box joint limits and actuator torque limits of one device (all vectors of size dof).
struct JointLimits {
  JointVector q_min;    ///< lower joint bound [rad]
  JointVector q_max;    ///< upper joint bound [rad]
  JointVector tau_max;  ///< actuator limit: |tau_i| <= tau_max_i [N m]
};

/// Abstract kinematic and dynamic model of a robot with dof() <= kMaxJoints actuated joints: a serial
/// robot, or a parallel mechanism reduced to its motors.
///
/// Sizes: every JointVector argument must have size dof(); a wrong size throws
/// std::invalid_argument (a programming error at the API boundary, never a runtime condition).
class RobotModel {
 public:
  virtual ~RobotModel() = default;

  /// Registry name, e.g. "phantom_premium", "phantom_omni".
  virtual std::string_view name() const = 0;
  /// Number of actuated joints.
  virtual int dof() const = 0;

  /// Tip position x = f(q) [m] in the device's base frame.
  virtual Vector3 forward_kinematics(const JointVector& q) const = 0;
  /// Positional Jacobian J(q) = df/dq, 3 x dof [m/rad].
  virtual TaskJacobian jacobian(const JointVector& q) const = 0;
  /// Analytic inverse kinematics on the device's normal posture branch.
  /// @return q [rad] with forward_kinematics(q) = x, or nullopt if x is unreachable or the
  ///         solution lies outside limits().
  virtual std::optional<JointVector> inverse_kinematics(const Vector3& x) const = 0;

  /// Joint-space inertia H(q) [kg m^2], symmetric positive definite inside limits().
  virtual JointMatrix mass_matrix(const JointVector& q) const = 0;
  /// Coriolis/centrifugal matrix C(q, dq) [kg m^2/s] (Christoffel symbols of H).
  virtual JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const = 0;
  /// Generalised gravity G(q) = dU/dq [N m].
  virtual JointVector gravity(const JointVector& q) const = 0;
  /// Potential energy U(q) [J] (gravity plus any modelled spring), up to a constant.
  virtual double potential_energy(const JointVector& q) const = 0;
  /// Joint and torque limits.
  virtual const JointLimits& limits() const = 0;

  /// Joint rates dq [rad/s] that move the tip at v [m/s] at q: J(q) dq = v. This default solves the
  /// 3 x 3 system by partial-pivot LU and returns nullopt where dof() != 3 or |det J(q)| is below
  /// kJointRatesDetTolerance (a singular posture: no finite rates, or v outside J's range). A model
  /// whose J has a zero row (a planar mechanism) overrides it. Does not allocate.
  virtual std::optional<JointVector> joint_rates(const JointVector& q, const Vector3& v) const;

  /// Forward dynamics ddq = H^-1 (tau - C dq - G) [rad/s^2]. This default forms H, C and G and
  /// solves by LDLT (no inverse formed); a model overrides it with a cheaper evaluation of the same
  /// equation (closed form, shared terms), held to this default by the identity tests. It is what
  /// the plant integrators and the predictor call several times per tick.
  virtual JointVector forward_dynamics(const JointVector& q, const JointVector& dq,
                                       const JointVector& tau) const;
  /// Inverse dynamics tau = H ddq + C dq + G [N m]; default from H, C, G, overridable like
  /// forward_dynamics().
  virtual JointVector inverse_dynamics(const JointVector& q, const JointVector& dq,
                                       const JointVector& ddq) const;
  /// Kinetic energy T = 0.5 dq^T H(q) dq [J].
  double kinetic_energy(const JointVector& q, const JointVector& dq) const;
  /// Total mechanical energy T + U [J].
  double total_energy(const JointVector& q, const JointVector& dq) const;
  /// tau clamped element-wise to [-tau_max, tau_max] [N m].
  JointVector saturate(const JointVector& tau) const;
  /// True if q_min <= q <= q_max element-wise (the box of limits()).
  bool within_limits(const JointVector& q) const;

 protected:
  /// Throws std::invalid_argument naming `what` if v.size() != dof().
  void check_size(const JointVector& v, const char* what) const;
};

/// Builds a model of robot_model_registry() (robots/model_registry.hpp) with its nominal parameters.
/// Built-in names: "phantom_premium", "phantom_omni", "spm4b" (the 4B-SPM on its motor angles,
/// robots/spm4b_model.hpp: no IK, NaN outside its assembled set); a plugin may add more.
/// @throws std::invalid_argument naming the unknown model and listing the known ones.
std::unique_ptr<RobotModel> make_robot_model(std::string_view name);

/// Names accepted by make_robot_model() (every registered model), sorted.
std::vector<std::string> known_robot_models();

}  // namespace teleop::robots
