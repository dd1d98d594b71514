#pragma once
/// The simulated slave device, without DDS: applies the newest valid effort command, integrates
/// the device at the loop rate (robots::make_simulated_device: a serial robot with mechanical end
/// stops, or the 4B-SPM), falls back to a safe stop when commands stop coming, and latches a fault
/// when the device reaches a state with no valid continuation (a Type-II singularity, a loss of
/// assembly).
#include <memory>
#include <optional>
#include <string>

#include "interaction/interaction_registry.hpp"
#include "interaction/two_port_tdpa.hpp"
#include "robots/simulated_device.hpp"
#include "runtime/messages.hpp"

namespace teleop::plant {

/// Settings of a PlantCore (from the scenario's plant service section).
struct PlantSettings {
  std::string robot_id;            ///< commands for any other robot are rejected
  double command_timeout_s = 0.05; ///< no valid command for longer -> safe stop [s]
  /// How far the controller's and the plant's run clocks may disagree [s], >= 0 (0 on one host):
  /// widens command_timeout_s as the limit of a command's age by its stamp.
  double clock_uncertainty_s = 0;
  JointVector safe_stop_damping;   ///< D [N m s/rad] of the safe stop
  JointVector safe_stop_stiffness; ///< K [N m/rad] pulling back to where the stop began
  int substeps = 1;                ///< RK4 substeps per loop period
  robots::SimulatedDeviceOptions device_options;  ///< how the device integrates (robots.<r>.constraint_projection)
};

/// Operating mode of the plant.
enum class Mode {
  following = 0,  ///< applying the newest valid command
  /// tau = G(q) - D dq + K (q_stop - q): gravity-compensated damped hold; for a device driven by
  /// joint rates (SimulatedDeviceEntry::commanded_by_joint_rates) D = 0 and G = 0: u = K (q_stop - q).
  safe_stop = 1,
  /// The device faulted (fault()): the simulation stops there, motors off (tau = 0), the device is
  /// held where it was with zero velocity, and commands are counted but never applied again. Latched
  /// for the rest of the run: the simulated mechanism has no valid state to resume from.
  fault = 2,
};
/// "following", "safe_stop", "fault".
const char* to_string(Mode mode);

/// Plant without DDS; the node feeds it commands and publishes its state.
class PlantCore {
 public:
  /// Starts at rest at q0 in safe stop (no command has arrived yet).
  PlantCore(const robots::RobotModel& model, const robots::JointFriction& friction, const JointVector& q0,
            PlantSettings settings);

  /// Offers a received command at plant time `now_s` [s], sent at `sent` (run clock). Invalid
  /// commands (other robot, wrong joint count, NaN/Inf, absurd values) and commands older by their
  /// stamp than command_timeout_s + clock_uncertainty_s (too_old) are counted and dropped; valid
  /// ones replace the held command.
  runtime::Rejection offer_command(const teleop_msg_JointEffortCommand& command, double now_s,
                                   const runtime::SampleTime& sent = {});

  /// Advances to time `now_s` [s]: integrates the `steps` periods of `dt_s` since the previous call
  /// with the torque chosen then (held, as a drive holds its last command; the safe-stop law is
  /// re-evaluated every period), then chooses the torque from `now_s` on: the newest valid command,
  /// or the safe stop if none arrived within the timeout or, given the run clock `now_run_ns` [ns]
  /// (give it when offer_command is given `sent`), if the held command's stamp is older than
  /// the limit; saturated to the actuator limits.
  /// A device fault during the periods ends the integration and enters Mode::fault.
  void step(double now_s, int64_t steps, double dt_s, std::optional<int64_t> now_run_ns = std::nullopt);

  Mode mode() const { return mode_; }
  /// Set by step() when the mode changed in that step; cleared by take_mode_change().
  std::optional<Mode> take_mode_change();
  const JointVector& q() const { return device_->q(); }
  const JointVector& dq() const { return device_->dq(); }
  /// Torque applied from the last step() on [N m] (after saturation).
  const JointVector& applied_torque() const { return tau_; }
  Vector3 tip_position() const { return device_->tip_position(); }
  Vector3 tip_velocity() const { return device_->tip_velocity(); }
  /// Sequence number of the command in use (0 before the first).
  uint64_t command_sequence() const { return command_seq_; }
  uint64_t command_state_sequence() const { return command_state_seq_; }
  /// Source time stamp of the command in use: the controller's tick that computed it [ns, run clock].
  int64_t command_time_ns() const { return command_time_ns_; }
  /// Source time stamp of the reference sample that command followed (the station's sample) [ns];
  /// 0 before the first command or if the controller had no reference.
  int64_t command_reference_time_ns() const { return command_reference_time_ns_; }
  const runtime::RejectionCounters& command_counters() const { return counters_; }
  /// Ticks whose chosen torque had to be clamped to tau_max.
  int64_t saturated_steps() const { return saturated_steps_; }
  int64_t safe_stop_entries() const { return safe_stop_entries_; }
  /// Joint-substep events at the device's mechanical end stops (joint limits).
  int64_t end_stop_hits() const { return device_->end_stop_hits(); }
  const robots::RobotModel& model() const { return model_; }
  /// Puts `environment` (a contact at the tip; nullptr: free space) into the simulation from the next
  /// step on: its force acts on the device at every integration stage.
  void set_environment(std::unique_ptr<interaction::Environment> environment);
  /// The environment, if any.
  const interaction::Environment* environment() const { return environment_.get(); }
  /// The environment's force on the tip at the end of the last step [N] (0 without one): measured_cf.
  Vector3 environment_force() const { return device_->tip_load_force(); }
  /// J(q)^T of that force [N m]: measured_jf.
  JointVector environment_joint_torque() const;
  /// Depth of the tip in the environment [m] (0 without contact or environment).
  double environment_penetration_m() const;
  /// With an environment: the slave port of the bilateral channel, (tau - G(q)) . dq booked once per
  /// step() at the state it ends in with the torque chosen for the coming period [J], kept apart.
  const interaction::PortEnergyFlow& slave_port_flow() const { return slave_port_flow_; }
  /// The simulated device (fault, fault time, singularity measure, constraint residual).
  const robots::SimulatedDevice& device() const { return *device_; }
  /// Valid commands that arrived after a fault (never applied).
  int64_t commands_ignored_in_fault() const { return ignored_in_fault_; }

 private:
  void enter_safe_stop();
  JointVector safe_stop_torque() const;

  const robots::RobotModel& model_;
  std::unique_ptr<robots::SimulatedDevice> device_;
  std::unique_ptr<interaction::Environment> environment_;
  interaction::PortEnergyFlow slave_port_flow_;
  PlantSettings settings_;
  Mode mode_ = Mode::safe_stop;
  std::optional<Mode> mode_change_;
  JointVector command_;
  std::optional<double> last_command_time_s_;
  runtime::AgeLimit command_age_limit_;
  int64_t command_sent_ns_ = 0;  ///< SampleTime::sent_ns of the held command [ns, run clock]
  bool fresh_since_stop_ = false;
  uint64_t command_seq_ = 0;
  uint64_t command_state_seq_ = 0;
  int64_t command_time_ns_ = 0;
  int64_t command_reference_time_ns_ = 0;
  JointVector hold_q_;
  JointVector tau_;
  runtime::RejectionCounters counters_;
  int64_t saturated_steps_ = 0;
  int64_t safe_stop_entries_ = 0;
  int64_t ignored_in_fault_ = 0;
};

}  // namespace teleop::plant
