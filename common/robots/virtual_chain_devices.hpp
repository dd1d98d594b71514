#pragma once
/// Seed 003's parallel mechanisms as simulated devices, driven through their massless virtual chain
/// (robots/virtual_chain_models.hpp; docs/models.md sections 7 and 8).
///
/// Velocity-driven (kinematic) devices: step() takes the chain's commanded joint RATES u [rad/s],
/// held over the period, not torques. Each substep integrates by RK4
///   d(theta_v)/dt = u,   dq_mech/dt = S(q_mech) eta,
/// eta = the platform velocity the chain imposes (3RRR: J_v(theta_v) u in the base frame; Delta:
/// platform_velocity_from_chain(J_c(t) u)), S the mechanism's null-space basis (three_rrr.hpp,
/// delta4.hpp). The chain's angles integrate exactly (u is constant over the period); the
/// mechanism's drift off its loop closure is O(h^4), measured by constraint_residual().
///
/// With SimulatedDeviceOptions::constraint_projection, after every substep the platform is put on
/// the chain's pose and every leg re-solved in closed form on its current branch (the sign of its
/// sin theta_k2 / sin theta_n2): the residual is then at rounding (~1e-16 m).
///
/// Faults, checked after every substep (so the fault time is exact to a substep) and latched: no
/// more motion, dq() = 0, fault_time_s() = the end of that substep.
/// - workspace_boundary: singularity_measure() < the device's threshold (a leg or the chain
///   stretched or folded), or, with the projection, a leg that cannot be assembled to the chain's
///   pose. The state is the substep's (assembled, just past the threshold); for a leg that cannot
///   be assembled, the one before the substep.
/// - loss_of_assembly: without the projection, constraint_residual() > kResidualTolerance_m; or a
///   non-finite state (then the state before the substep is kept).
/// Nothing on the hot path allocates.
#include <array>
#include <optional>

#include "core/types.hpp"
#include "robots/simulated_device.hpp"
#include "robots/virtual_chain_models.hpp"

namespace teleop::robots::virtual_chain {

/// Loop-closure residual above which a device without projection latches loss_of_assembly [m]:
/// 0.1 mm, ~1e9 times the drift of a smooth 10 s run at 1 kHz (docs/models.md), so it trips only
/// where the integration has really left the mechanism.
inline constexpr double kResidualTolerance_m = 1e-4;

/// The 3RRR-(RRR)v as a device: state the full q_mech (15, three_rrr.hpp; the chain's angles are
/// q_mech[12..14]).
class ThreeRrrDevice final : public SimulatedDevice {
 public:
  using Coordinates = parallel::three_rrr::Coordinates;
  /// workspace_boundary below this singularity_margin (min |sin theta_k2| over legs and chain) [-]:
  /// 0.02, i.e. ~1e-5 m before a leg's full stretch on the table of docs/models.md s.7
  /// (margin ~ 6.1 sqrt(distance to the stretch [m]): 0.194 at 1 mm, 0.062 at 0.1 mm).
  static constexpr double kSingularityThreshold = 0.02;

  /// Starts at rest at the home posture: P = O, theta_p = 0, every chain on the model's branches.
  explicit ThreeRrrDevice(const ThreeRrrModel& model, const SimulatedDeviceOptions& options = {});

  /// Advances by dt_s [s] in `substeps` RK4 substeps, the chain's joint rates u [rad/s] held.
  /// @throws std::invalid_argument on a wrong u size, non-finite u, dt_s <= 0 or substeps < 1
  DeviceFault step(const JointVector& u, double dt_s, int substeps = 1) override;
  /// Assembles the mechanism to the chain's pose (three_rrr::assemble_from_chain on the model's
  /// branches); dq is the rate dq() then reports. Clears a fault.
  /// @throws std::invalid_argument on wrong sizes, non-finite values, a pose some leg cannot reach,
  ///         or singularity_margin <= kSingularityThreshold there
  void set_state(const JointVector& q, const JointVector& dq) override;
  const JointVector& q() const override { return q_; }    ///< the chain's angles [rad]
  const JointVector& dq() const override { return dq_; }  ///< the chain's rates of the last step [rad/s]
  /// The PLATFORM's centre (x_p, y_p, 0) [m] from the integrated q_mech (not the chain's tip).
  Vector3 tip_position() const override { return {qm_(0), qm_(1), 0.0}; }
  /// The platform's velocity (eta's linear part, 0) [m/s] the chain's rates impose at the state.
  Vector3 tip_velocity() const override;
  double time_s() const override { return time_s_; }
  const RobotModel& model() const override { return model_; }
  DeviceFault fault() const override { return fault_; }
  std::optional<double> fault_time_s() const override { return fault_time_s_; }
  /// three_rrr::singularity_margin(q_mech) (the three legs and the virtual chain) [-].
  double singularity_measure() const override { return measure_; }
  /// |Phi(q_mech)| over the position rows of the three legs [m] (tip of leg k minus P; the angle rows
  /// and the virtual chain's rows, see platform_error_m(), are left out).
  double constraint_residual() const override { return residual_; }

  /// Where the chain puts the platform centre, (x, y, 0) [m].
  std::optional<Vector3> chain_tip_position() const override;
  /// |platform centre - chain tip| [m] (the virtual chain's position rows of Phi).
  double platform_error_m() const { return platform_error_m_; }
  /// The full mechanism q_mech (layout in three_rrr.hpp).
  const Coordinates& mechanism_q() const { return qm_; }
  bool constraint_projection() const { return options_.constraint_projection; }

 private:
  const ThreeRrrModel& model_;
  SimulatedDeviceOptions options_;
  std::array<parallel::three_rrr::SerialChain, parallel::three_rrr::kChains> chains_;
  Coordinates qm_ = Coordinates::Zero();
  JointVector q_, dq_;
  double time_s_ = 0.0;
  DeviceFault fault_ = DeviceFault::none;
  std::optional<double> fault_time_s_;
  double measure_ = 1.0, residual_ = 0.0, platform_error_m_ = 0.0;

  Coordinates derivative(const Coordinates& qm, const Eigen::Vector3d& u) const;
  /// The platform on the chain's pose, the legs re-solved on their branches; false if a leg cannot.
  bool project(Coordinates& qm) const;
  void measure();
};

/// The Delta-4 (4-RUSR) as a device: state the full q_mech (16, delta4.hpp) and the chain's
/// angles t (3).
class Delta4Device final : public SimulatedDevice {
 public:
  using Coordinates = parallel::delta4::Coordinates;
  /// workspace_boundary below min(singularity_measure(q_mech), chain_singularity_measure(t)) of
  /// 0.01 [-]: on the Z axis ~0.2 mm above the legs' full stretch z* = -0.344819 m (the measure is
  /// 0.013 at z = -0.3445 m and 0.0013 at -0.34482 m, docs/models.md s.8).
  static constexpr double kSingularityThreshold = 0.01;

  /// Starts at rest with the platform at the home point (0, 0, -0.25) m, the chain on the model's
  /// inverse kinematics, the legs on the model's branch.
  explicit Delta4Device(const Delta4Model& model, const SimulatedDeviceOptions& options = {});

  /// As ThreeRrrDevice::step().
  DeviceFault step(const JointVector& u, double dt_s, int substeps = 1) override;
  /// Puts the platform on the chain's pose (platform_pose_from_chain) and assembles the legs on the
  /// model's branch; dq is the rate dq() then reports. Clears a fault.
  /// @throws std::invalid_argument on wrong sizes, non-finite values, a pose some leg cannot reach,
  ///         or the measure <= kSingularityThreshold there
  void set_state(const JointVector& q, const JointVector& dq) override;
  const JointVector& q() const override { return q_; }    ///< the chain's angles [rad]
  const JointVector& dq() const override { return dq_; }  ///< the chain's rates of the last step [rad/s]
  /// The PLATFORM's centre (x, y, z) [m] from the integrated q_mech (not the chain's tip).
  Vector3 tip_position() const override { return qm_.head<3>(); }
  /// The platform's velocity (Xdot, 0, Zdot) [m/s] the chain's rates impose at the state.
  Vector3 tip_velocity() const override;
  double time_s() const override { return time_s_; }
  const RobotModel& model() const override { return model_; }
  DeviceFault fault() const override { return fault_; }
  std::optional<double> fault_time_s() const override { return fault_time_s_; }
  /// min(delta4::singularity_measure(q_mech), delta4::chain_singularity_measure(t)) [-].
  double singularity_measure() const override { return measure_; }
  /// |Phi(q_mech)| over all 12 rows (every row is a position) [m].
  double constraint_residual() const override { return residual_; }

  /// Where the chain puts the platform centre, base + (X, 0, Z) [m].
  std::optional<Vector3> chain_tip_position() const override;
  /// |platform centre - chain tip| [m].
  double platform_error_m() const { return platform_error_m_; }
  /// The full mechanism q_mech (layout in delta4.hpp).
  const Coordinates& mechanism_q() const { return qm_; }
  bool constraint_projection() const { return options_.constraint_projection; }

 private:
  const Delta4Model& model_;
  SimulatedDeviceOptions options_;
  Coordinates qm_ = Coordinates::Zero();
  parallel::delta4::ChainAngles t_ = parallel::delta4::ChainAngles::Zero();
  JointVector q_, dq_;
  double time_s_ = 0.0;
  DeviceFault fault_ = DeviceFault::none;
  std::optional<double> fault_time_s_;
  double measure_ = 1.0, residual_ = 0.0, platform_error_m_ = 0.0;

  Coordinates derivative(const Coordinates& qm, const parallel::delta4::ChainAngles& t, const Eigen::Vector3d& u) const;
  bool project(Coordinates& qm, const parallel::delta4::ChainAngles& t) const;
  void measure();
};

}  // namespace teleop::robots::virtual_chain
