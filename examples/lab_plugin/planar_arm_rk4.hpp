#pragma once
/// The planar arm's simulated device: what a plant runs when the scenario's robot is a planar_arm.
/// Classical RK4 of H(q) ddq + C(q, dq) dq + G(q) = tau - tau_f(dq), with the joint friction the plant
/// hands over (robots::JointFriction: viscous plus tanh-smoothed Coulomb, as the built-in
/// serial_rigid_body device applies it) and inelastic end stops at the joint box, whose faces are
/// the arm's mechanical stops (outside it the IK branch is lost and the elbow may pass through the
/// stretched-out singularity).
#include <cstdint>
#include <memory>
#include <string_view>

#include "core/types.hpp"
#include "robots/friction.hpp"
#include "robots/integrators.hpp"
#include "robots/model_registry.hpp"
#include "robots/robot_model.hpp"
#include "robots/simulated_device.hpp"

namespace lab {

/// The device's registry name (the planar_arm entry's `device`).
inline constexpr std::string_view kPlanarArmRk4Name = "planar_arm_rk4";

class PlanarArmRk4Device final : public teleop::robots::SimulatedDevice {
 public:
  /// Starts at rest at the posture of the joint box nearest q = 0 (the stretched-out arm is outside
  /// it). `model` must outlive the device. It is the planar arm, or the plant's
  /// mass-scaled wrapper of it (robots::ScaledMassModel, `mass_scale` in a scenario): the device
  /// calls it through RobotModel only.
  /// @throws std::invalid_argument unless model.name() is "planar_arm" with 2 joints, or if a friction
  ///         vector has a size other than 0 or 2
  PlanarArmRk4Device(const teleop::robots::RobotModel& model, const teleop::robots::JointFriction& friction,
                     bool end_stops = true);

  /// Advances by dt_s [s] in `substeps` RK4 steps, tau [N m] held. Never faults. Does not allocate.
  /// @throws std::invalid_argument on a tau of size other than 2, non-finite tau, dt_s <= 0 or substeps < 1
  teleop::robots::DeviceFault step(const teleop::JointVector& tau, double dt_s, int substeps = 1) override;
  /// @throws std::invalid_argument unless q and dq have size 2 and are finite
  void set_state(const teleop::JointVector& q, const teleop::JointVector& dq) override;

  const teleop::JointVector& q() const override { return state_.q; }    ///< [rad]
  const teleop::JointVector& dq() const override { return state_.dq; }  ///< [rad/s]
  teleop::Vector3 tip_position() const override { return model_.forward_kinematics(state_.q); }
  teleop::Vector3 tip_velocity() const override { return model_.jacobian(state_.q) * state_.dq; }
  double time_s() const override { return time_s_; }
  const teleop::robots::RobotModel& model() const override { return model_; }
  /// Joint-substep events at an end stop since construction.
  int64_t end_stop_hits() const override { return end_stop_hits_; }
  /// Mechanical energy T + U of the current state [J].
  double energy() const { return model_.total_energy(state_.q, state_.dq); }

 private:
  const teleop::robots::RobotModel& model_;
  teleop::robots::JointFriction friction_;
  bool end_stops_;
  teleop::robots::JointState state_;
  double time_s_ = 0.0;
  int64_t end_stop_hits_ = 0;

  void apply_end_stops();
};

/// The device's registry entry: "planar_arm_rk4", making a PlanarArmRk4Device with its end stops on.
teleop::robots::SimulatedDeviceEntry planar_arm_rk4_entry();

}  // namespace lab
