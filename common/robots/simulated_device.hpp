#pragma once
/// What a plant simulates: a device driven by joint torques, or by joint rates for a kinematic
/// device. The kinds built in:
/// - serial robots (SimulatedRobot: RobotModel + friction, RK4, mechanical end stops);
/// - the 4B-SPM (Spm4bDevice: closed-chain simulator with Newton projection, which can reach a
///   Type-II singularity or lose its assembly, reported as a fault);
/// - seed 003's parallel mechanisms driven through their massless virtual chain
///   (robots/virtual_chain_devices.hpp: velocity-driven, step() takes the chain's joint rates).
/// make_simulated_device() picks the kind the model's registry entry names (robots/model_registry.hpp).
#include <cstdint>
#include <memory>
#include <optional>

#include "core/types.hpp"
#include "robots/friction.hpp"
#include "robots/robot_model.hpp"
#include "robots/spm4b.hpp"

namespace teleop::robots {

/// A condition after which the simulation has no valid continuation.
enum class DeviceFault {
  none = 0,
  type_ii_singularity = 1,  ///< a parallel mechanism's passive Jacobian lost rank (det A -> 0)
  loss_of_assembly = 2,     ///< the closed chains cannot close near the previous posture
  /// A leg of a parallel mechanism stretched or folded, or the virtual chain singular: the
  /// platform's pose leaves what the legs can reach.
  workspace_boundary = 3,
};
/// "none", "type_ii_singularity", "loss_of_assembly", "workspace_boundary".
const char* to_string(DeviceFault fault);

/// A force at the tool tip that depends on the tip's motion (a contact, the operator's grip): a
/// device that takes one evaluates it at every integration stage and adds tau = J(q)^T F to the
/// torque, so a stiff contact is part of the ODE, not a force held over a period.
class TipLoad {
 public:
  virtual ~TipLoad() = default;
  /// The force on the tip [N], in the robot's base frame, at tip position `x_m` [m] and velocity
  /// `v_m_s` [m/s]. Must not allocate.
  virtual Vector3 force(const Vector3& x_m, const Vector3& v_m_s) const = 0;
};

/// Options of a simulated device that its registry entry may offer (SimulatedDeviceEntry).
struct SimulatedDeviceOptions {
  /// After every integration substep, put the mechanism back on its constraint manifold (the
  /// platform on the driving chain's pose, the legs re-solved on their current branch), so the
  /// loop-closure residual stays at rounding. Only for a device whose entry has
  /// offers_constraint_projection; without it the drift of the integration is left and measured.
  bool constraint_projection = false;
};

class SimulatedDevice {
 public:
  virtual ~SimulatedDevice() = default;

  /// Adds `load` (nullptr: none) to every later step(); it must outlive its use. @throws
  /// std::invalid_argument from a device that cannot apply a tip force (its registry entry's
  /// SimulatedDeviceEntry::refuses_tip_load says why).
  virtual void set_tip_load(const TipLoad* load);
  /// The force the tip load exerted at the end of the last step [N] (0 without one).
  virtual Vector3 tip_load_force() const { return Vector3::Zero(); }

  /// Advances by dt_s [s] in `substeps` steps, tau [N m] held constant. After a fault the device
  /// does not move any more (every later step is a no-op) and fault() says why.
  /// @throws std::invalid_argument on a wrong tau size, non-finite tau, dt_s <= 0 or substeps < 1
  virtual DeviceFault step(const JointVector& tau, double dt_s, int substeps = 1) = 0;
  /// Replaces the state (sizes dof). @throws std::invalid_argument on wrong sizes, or where the
  /// device cannot be (a posture that does not assemble).
  virtual void set_state(const JointVector& q, const JointVector& dq) = 0;

  virtual const JointVector& q() const = 0;   ///< joint (motor) positions [rad]
  virtual const JointVector& dq() const = 0;  ///< joint velocities [rad/s]; zero after a fault
  virtual Vector3 tip_position() const = 0;   ///< forward kinematics of q [m]
  virtual Vector3 tip_velocity() const = 0;   ///< J(q) dq [m/s]
  virtual double time_s() const = 0;          ///< simulated time since construction [s]
  virtual const RobotModel& model() const = 0;

  virtual DeviceFault fault() const { return DeviceFault::none; }
  /// Simulated time of the fault [s], if one happened.
  virtual std::optional<double> fault_time_s() const { return std::nullopt; }
  /// Distance to a singularity in [0, 1], cheap enough to read every period. For a parallel
  /// mechanism with n x n passive Jacobian A: sigma_min(A) / sigma_max(A) exactly where
  /// 1 / (|A|_F |A^-1|_F) (a lower bound on it, at least 1/n of it: 1/6 for the 4B-SPM) is below the
  /// Type-II threshold, that bound elsewhere, so it is below the threshold exactly when the device
  /// faults, and needs an SVD only near the singularity. 1 for a serial robot (never singular in
  /// this sense).
  virtual double singularity_measure() const { return 1.0; }
  /// Residual of the closure constraints [model units, m^2 for the 4B-SPM]; 0 for a serial robot.
  virtual double constraint_residual() const { return 0.0; }
  /// Joint-substep events at mechanical end stops (serial robots).
  virtual int64_t end_stop_hits() const { return 0; }
  /// A device driven through a virtual chain (SimulatedDeviceEntry::commanded_by_joint_rates): where
  /// the chain puts the tip [m], while tip_position() is where the mechanism's own integrated
  /// coordinates put it (their distance is the integration's drift); nullopt for other devices.
  virtual std::optional<Vector3> chain_tip_position() const { return std::nullopt; }
};

namespace spm4b {
class Model;

/// The 4B-SPM as a simulated device (Spm4bSimulator: Runge-Kutta-Nystrom on the motor angles, passive angles
/// re-solved by Newton at every stage and step). Joint friction, if given, is evaluated at the
/// start of each substep and held over it. No end stops: the model's box is not mechanical.
class Spm4bDevice final : public SimulatedDevice {
 public:
  /// Starts at rest at theta = 0 in the reference posture.
  /// @throws std::invalid_argument if a friction vector has a size other than 0 or 3
  Spm4bDevice(const Model& model, const JointFriction& friction = {});

  DeviceFault step(const JointVector& tau, double dt_s, int substeps = 1) override;
  /// Solves the posture by continuation from the reference posture along the straight line.
  void set_state(const JointVector& q, const JointVector& dq) override;
  const JointVector& q() const override { return q_; }
  const JointVector& dq() const override { return dq_; }
  Vector3 tip_position() const override;
  Vector3 tip_velocity() const override;
  double time_s() const override { return time_s_; }
  const RobotModel& model() const override;
  DeviceFault fault() const override { return fault_; }
  std::optional<double> fault_time_s() const override { return fault_time_s_; }
  double singularity_measure() const override { return sim_->singularity_measure(); }
  double constraint_residual() const override { return sim_->residual(); }
  /// The underlying simulator (full posture, passive angles).
  const Spm4bSimulator& simulator() const { return *sim_; }

 private:
  const Model& model_;
  JointFriction friction_;
  std::unique_ptr<Spm4bSimulator> sim_;
  JointVector q_, dq_;
  double time_s_ = 0.0;
  DeviceFault fault_ = DeviceFault::none;
  std::optional<double> fault_time_s_;

  void sync();
};
}  // namespace spm4b

/// The simulated device for `model`: the SimulatedDeviceEntry its RobotModelEntry names
/// (robots/model_registry.hpp): an Spm4bDevice for the 4B-SPM, a SimulatedRobot with its mechanical
/// end stops on for the serial models, a virtual-chain device for three_rrr and delta4. `model`
/// must outlive the device.
/// @throws std::invalid_argument for a model that is not registered, for options.constraint_projection
///         with a device whose entry does not offer it, or like the constructors.
std::unique_ptr<SimulatedDevice> make_simulated_device(const RobotModel& model, const JointFriction& friction,
                                                       const SimulatedDeviceOptions& options = {});

}  // namespace teleop::robots
