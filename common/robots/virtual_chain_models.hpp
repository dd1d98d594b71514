#pragma once
/// Seed 003's parallel mechanisms as robot models on their massless virtual (RRR)v chain
/// (docs/models.md sections 7 and 8). The chain's three joints ARE the robot's joints: a station
/// moves the chain, a controller commands the chain's joint RATES, and the plant's device
/// (robots/virtual_chain_devices.hpp) integrates the parallel mechanism that follows the chain.
///
/// Both models are kinematic: the dynamics are those of an ideal velocity source. mass_matrix() = I,
/// coriolis_matrix() = 0, gravity() = 0, potential_energy() = 0, so forward_dynamics() is the
/// command itself; for these models the command is a joint rate [rad/s], not a torque, and
/// limits().tau_max is the chain's joint RATE limit [rad/s] (kRateLimitRadS). The joint box
/// |q_i| <= 2 pi only validates (the chain has no end stops). No method allocates.
#include <optional>
#include <string_view>

#include "core/types.hpp"
#include "robots/parallel/delta4.hpp"
#include "robots/parallel/three_rrr.hpp"
#include "robots/robot_model.hpp"

namespace teleop::robots::virtual_chain {

/// Joint RATE limit of both chains [rad/s] (limits().tau_max): the platform moves at up to
/// ~5 rad/s x 0.1 m = 0.5 m/s, well above the seed's trajectories (a few cm/s).
inline constexpr double kRateLimitRadS = 5.0;
/// Joint box of both chains [rad]: |q_i| <= 2 pi (a validation box, not a stop).
inline constexpr double kJointBoxRad = 6.283185307179586;
/// |sin t2| of a chain below which joint_rates() declares it singular (no finite rates) [-].
inline constexpr double kChainSingularSin = 1e-9;
/// |tip component out of the chain's plane| above which inverse_kinematics() refuses [m], and
/// |velocity component out of the plane| above which joint_rates() refuses [m/s].
inline constexpr double kOutOfPlanePosition = 1e-9;
inline constexpr double kOutOfPlaneVelocity = 1e-12;

// ---- three_rrr -----------------------------------------------------------------------------------

/// The 3RRR-(RRR)v's parameters as a robot: the mechanism (the virtual chain is chain kVirtual) and
/// the elbow branch of every chain (sign of sin theta_k2). The virtual chain's branch is the one
/// inverse_kinematics() returns; the legs' are the ones a device assembles on.
struct ThreeRrrSetup {
  parallel::three_rrr::Parameters mechanism{};
  parallel::three_rrr::Branches branches{1, 1, 1, 1};
};

/// The 3RRR's virtual chain as a robot, dof 3: q = (theta_v1, theta_v2, theta_v3) [rad] of
/// three_rrr.hpp (the chain mounted at pi/4). The tip is the platform centre P = (x_p, y_p, 0) [m]
/// in the base frame; the chain also sets theta_p, which the tip does not show.
class ThreeRrrModel final : public RobotModel {
 public:
  explicit ThreeRrrModel(const ThreeRrrSetup& setup = {});

  std::string_view name() const override { return "three_rrr"; }
  int dof() const override { return 3; }
  /// (x_p, y_p, 0) [m]: the chain's tip (three_rrr::chain_forward of the virtual chain).
  Vector3 forward_kinematics(const JointVector& q) const override;
  /// d(x_p, y_p, 0)/dq [m/rad]: the chain's positional rows; the z row is zero.
  TaskJacobian jacobian(const JointVector& q) const override;
  /// The chain's inverse for P = (x.x, x.y) with the platform angle held at theta_p = 0, on the
  /// virtual chain's branch; nullopt if unreachable or |x.z| > kOutOfPlanePosition.
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override;
  /// The rates that move P at v with the platform angle held (omega = 0): the inverted velocity
  /// propagation three_rrr::chain_rates(v_x, v_y, 0). nullopt if |v.z| > kOutOfPlaneVelocity or
  /// |sin theta_v2| < kChainSingularSin.
  std::optional<JointVector> joint_rates(const JointVector& q, const Vector3& v) const override;
  /// I: kinematic model (see the file comment).
  JointMatrix mass_matrix(const JointVector& q) const override;
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override;  ///< 0
  JointVector gravity(const JointVector& q) const override;                               ///< 0
  double potential_energy(const JointVector& q) const override;                           ///< 0
  const JointLimits& limits() const override { return limits_; }

  const ThreeRrrSetup& setup() const { return setup_; }
  /// The virtual chain (three_rrr::chain(mechanism, kVirtual)).
  const parallel::three_rrr::SerialChain& chain() const { return chain_; }

 private:
  ThreeRrrSetup setup_;
  parallel::three_rrr::SerialChain chain_;
  JointLimits limits_;
};

// ---- delta4 --------------------------------------------------------------------------------------

/// The Delta-4's parameters as a robot: the mechanism, its (RRR)v chain in the X-Z plane, the legs'
/// assembly branch, and the chain's inverse-kinematics choices.
struct Delta4Setup {
  parallel::delta4::Parameters mechanism{};
  parallel::delta4::ChainParameters chain{};
  parallel::delta4::Branch legs = parallel::delta4::kDefaultBranch;
  /// The chain's last-link angle theta_p [rad] that inverse_kinematics() holds: 0 (the last link
  /// along +X). With the chain base at (0, 0, -0.25) m the wrist then stays 0.125..0.168 m from the
  /// base over the Delta's whole Z range on its axis (-0.3448..-0.1375 m), inside the 2R reach
  /// [0.019, 0.211] m with |sin t2| > 0.95 (docs/models.md section 8).
  double chain_theta_p_rad = 0.0;
  /// The chain's elbow for inverse_kinematics(): the sign of sin t2.
  int chain_elbow = 1;
};

/// The Delta-4's (RRR)v chain as a robot, dof 3: q = (t1, t2, t3) [rad] of delta4.hpp. The tip is
/// the Delta's platform centre that follows the chain: base + (X, 0, Z) [m] (platform_pose_from_chain).
class Delta4Model final : public RobotModel {
 public:
  explicit Delta4Model(const Delta4Setup& setup = {});

  std::string_view name() const override { return "delta4"; }
  int dof() const override { return 3; }
  /// base + (X, 0, Z) [m].
  Vector3 forward_kinematics(const JointVector& q) const override;
  /// d(tip)/dq [m/rad]: the chain's X and Z rows; the y row is zero.
  TaskJacobian jacobian(const JointVector& q) const override;
  /// The chain's inverse for the tip x with theta_p held at setup().chain_theta_p_rad, on
  /// setup().chain_elbow; nullopt if unreachable or |x.y - base.y| > kOutOfPlanePosition.
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override;
  /// delta4::chain_inverse_velocity(v_x, v_z, theta_p dot = 0); nullopt if |v.y| > kOutOfPlaneVelocity
  /// or |sin t2| < kChainSingularSin.
  std::optional<JointVector> joint_rates(const JointVector& q, const Vector3& v) const override;
  /// I: kinematic model (see the file comment).
  JointMatrix mass_matrix(const JointVector& q) const override;
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override;  ///< 0
  JointVector gravity(const JointVector& q) const override;                               ///< 0
  double potential_energy(const JointVector& q) const override;                           ///< 0
  const JointLimits& limits() const override { return limits_; }

  const Delta4Setup& setup() const { return setup_; }

 private:
  Delta4Setup setup_;
  JointLimits limits_;
};

}  // namespace teleop::robots::virtual_chain
