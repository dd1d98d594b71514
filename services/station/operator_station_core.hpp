#pragma once
/// A station with a person in the loop, without DDS (docs/bilateral.md): the simulated master device
/// held by an operator model that pulls it along the path the operator intends (the station's
/// reference), and, with a feedback law (a bilateral architecture's master half), the force the
/// master renders from what the slave side sent. The master's torque is G(q), the gravity
/// compensation a haptic device's driver runs, plus J(q)^T of the rendered force; the hand's grip
/// force acts on the handle at every integration stage (robots::TipLoad). The console (dead-man,
/// clutch, force-feedback scale) fades the rendered force; while the operator has let go, the master
/// holds where it was released.
#include <memory>
#include <optional>
#include <string>

#include "control/reference.hpp"
#include "interaction/interaction_registry.hpp"
#include "interaction/two_port_tdpa.hpp"
#include "robots/simulated_robot.hpp"
#include "runtime/messages.hpp"
#include "runtime/stale_watch.hpp"

namespace teleop::station {

/// How the slave side's samples are read (from the station's `feedback` section).
struct RemoteSettings {
  std::string slave_id;               ///< robot id the slave's samples must carry
  double scale = 1.0;                 ///< slave target = offset + scale * master tip [-]
  Vector3 offset_m = Vector3::Zero(); ///< [m], slave frame
  double state_max_age_s = 0.05;      ///< the state link's max age [s]
  double force_max_age_s = 0.05;      ///< the force link's max age [s]
  double channel_max_age_s = 0.05;    ///< the ChannelPort link's max age [s] (two-port passivity)
  double clock_uncertainty_s = 0;     ///< widens both age limits [s]
};

class OperatorStationCore {
 public:
  /// @param hand      the operator model (required)
  /// @param intent    the path the operator intends, in the master's base frame (required)
  /// @param port      the feedback law (nullptr: the master renders nothing)
  /// @param substeps  device substeps per period, each followed by one step of the hand, >= 1
  /// @param console   the operator's controls over the run (docs/bilateral.md, "Console")
  OperatorStationCore(const robots::RobotModel& model, const robots::JointFriction& friction, const JointVector& q0,
                      std::unique_ptr<interaction::OperatorModel> hand, std::unique_ptr<control::ReferenceGenerator> intent,
                      std::unique_ptr<interaction::MasterPort> port, RemoteSettings remote, int substeps,
                      config::ConsoleConfig console = {});

  /// Offers the slave's tip state (TaskState of remote.slave_id) at station time `now_s`, sent at
  /// `sent`; invalid or too old ones are counted and dropped (like a controller's inputs).
  runtime::Rejection offer_slave_state(const teleop_msg_TaskState& state, double now_s, const runtime::SampleTime& sent = {});
  /// Offers the slave's contact force (Wrench of remote.slave_id); as offer_slave_state.
  runtime::Rejection offer_slave_force(const teleop_msg_Wrench& wrench, double now_s, const runtime::SampleTime& sent = {});

  /// Offers the slave port's ChannelPort (two-port passivity, wave variables): its reported inflow
  /// becomes the master port's budget, its wave the one the master's transform reads. Invalid, too old, or reporting less energy than an earlier sample (an inflow never
  /// decreases: out_of_range) is counted and dropped.
  runtime::Rejection offer_slave_channel(const teleop_msg_ChannelPort& channel, double now_s,
                                         const runtime::SampleTime& sent = {});

  /// Advances to run time `t_s` [s]: integrates the `steps` periods of `dt_s` since the previous call
  /// (the device with the torque chosen at the start of each period, the hand in between its
  /// substeps), then samples the intent, asks the port for the force of the coming period and
  /// chooses the torque. After the call the accessors describe time t_s.
  void step(double t_s, int64_t steps, double dt_s);

  const control::TaskTarget& reference() const { return intent_now_; }  ///< the intended point at t_s
  const JointVector& measured_q() const { return robot_.q(); }
  const JointVector& measured_dq() const { return robot_.dq(); }
  Vector3 measured_tip_position() const { return robot_.tip_position(); }
  Vector3 measured_tip_velocity() const { return robot_.tip_velocity(); }
  const JointVector& torque() const { return tau_; }                     ///< applied from t_s on [N m]
  Vector3 hand_position() const { return hand_->hand_position(); }       ///< [m]
  Vector3 hand_force() const { return robot_.tip_load_force(); }         ///< the grip's force on the handle [N]
  const Vector3& feedback_force() const { return feedback_; }            ///< rendered from t_s on [N]
  double hand_energy_j() const { return hand_energy_j_; }                ///< integral of F_hand . v [J]
  double feedback_energy_j() const { return feedback_energy_j_; }        ///< integral of F_fb . v [J]
  /// The master port's energy kept apart: into the channel (F_fb . v < 0) and out of it [J], booked
  /// per period (the period's substeps summed, as feedback_energy_j = out - in).
  const interaction::PortEnergyFlow& port_flow() const { return port_flow_; }
  /// The slave port's inflow as its last ChannelPort reported it [J] (0 without one).
  double slave_channel_in_j() const { return remote_.channel_in_j; }
  const runtime::RejectionCounters& channel_counters() const { return channel_counters_; }
  const runtime::StaleWatch& channel_watch() const { return channel_watch_; }
  /// The console at t_s: the dead-man as the operator holds it, the clutch, the force-feedback scale.
  bool operator_holds() const { return present_; }
  bool clutched() const { return clutch_; }
  double force_feedback_scale() const { return scale_; }
  /// What the console tells the slave side: the operator holds the master and what the station
  /// renders is not stale (a feedback link that went stale counts as letting go: the slave holds).
  bool operator_present() const;
  /// The gain on the feedback law's force after the fade [0, 1].
  double feedback_gain() const { return gain_; }
  /// The workspace offset after the clutch re-indexings so far [m] (slave frame).
  const Vector3& offset_m() const { return settings_.offset_m; }
  const runtime::RejectionCounters& state_counters() const { return state_counters_; }
  const runtime::RejectionCounters& force_counters() const { return force_counters_; }
  const runtime::StaleWatch& state_watch() const { return state_watch_; }
  const runtime::StaleWatch& force_watch() const { return force_watch_; }
  /// The links' last fresh/stale transition, once (StaleWatch::take_change).
  std::optional<bool> take_state_change() { return state_watch_.take_change(); }
  std::optional<bool> take_force_change() { return force_watch_.take_change(); }
  /// Periods whose rendered force was clamped by the master's torque limits.
  int64_t saturated_periods() const { return saturated_; }
  const interaction::OperatorModel& hand() const { return *hand_; }
  const interaction::MasterPort* port() const { return port_.get(); }
  const robots::RobotModel& model() const { return model_; }

 private:
  const robots::RobotModel& model_;
  robots::SimulatedRobot robot_;
  std::unique_ptr<interaction::OperatorModel> hand_;
  std::unique_ptr<control::ReferenceGenerator> intent_;
  std::unique_ptr<interaction::MasterPort> port_;
  RemoteSettings settings_;
  int substeps_;
  runtime::AgeLimit state_age_, force_age_, channel_age_;
  runtime::StaleWatch state_watch_, force_watch_, channel_watch_;
  runtime::RejectionCounters state_counters_, force_counters_, channel_counters_;
  interaction::PortEnergyFlow port_flow_;
  interaction::RemoteSlave remote_;
  control::TaskTarget intent_now_;
  Vector3 feedback_ = Vector3::Zero();
  JointVector tau_;
  double hand_energy_j_ = 0, feedback_energy_j_ = 0;
  int64_t saturated_ = 0;
  // the console
  config::ConsoleConfig console_;
  std::size_t next_event_ = 0;
  bool present_ = true, clutch_ = false;
  double scale_ = 1.0, gain_ = 1.0;
  Vector3 clutch_from_ = Vector3::Zero();  ///< the master's tip when the clutch was pressed [m]
  Vector3 released_at_ = Vector3::Zero();  ///< the master's tip when the operator let go [m]

  void apply_console(double t_s, double dt_s);
  void integrate_period(double t0_s, double dt_s);
  void control_at(double t_s, double dt_s);
};

}  // namespace teleop::station
