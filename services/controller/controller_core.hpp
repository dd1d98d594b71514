#pragma once
/// The controller without DDS: a joint-space law on the slave, any control::ControlLaw (the
/// registered laws: control/laws/law_registry.hpp; PD+G, seed 002 eq. 2.2, state feedback with
/// integral action, seed 000 chapter 3, computed torque, ...). The reference arrives either in task space (the master's tip, or the station's
/// setpoint), mapped into the slave's workspace (target = offset + scale * reference) and into the
/// slave's joints by the slave's IK, or in joint space (qd, dqd as they are).
/// With a predictor (seed 002 section 3.3, PD+G only), PD+G acts on rho, the prediction of the
/// slave's state when the command will reach it (horizon h + the state sample's age), instead of on
/// the state.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/control_law.hpp"
#include "control/predictor.hpp"
#include "control/state_space.hpp"
#include "control/task_to_joint.hpp"
#include "interaction/two_port_tdpa.hpp"
#include "runtime/messages.hpp"
#include "runtime/stale_watch.hpp"

namespace teleop::controller {

/// The slave port of a two-port passivity method (docs/bilateral.md, "Passivity"), run by the
/// controller that follows a station with `feedback.passivity: two_port_tdpa`.
struct SlavePortSettings {
  std::string master_id;             ///< the robot id the master's ChannelPort must carry
  double max_age_s = 0.05;           ///< the ChannelPort link's max age [s] (stale: only reported)
  double period_s;                   ///< the plant's period, over which each command is applied [s], > 0
  /// True: the two-port TDPA's controller limits the torque; false: the port is only observed (its
  /// flows logged), as with wave variables.
  bool limit = true;
};

struct ControllerSettings {
  std::string robot_id;            ///< robot commanded; states of any other robot are rejected
  /// The robot id a joint-space reference must carry (empty: robot_id): a joint station's setpoint
  /// names the robot it commands; another robot's measured_js (seed 002 App. B's master) names that robot.
  std::string joint_reference_robot_id;
  /// The law, built for the controller's model (by its registry entry, control::build_law, or a
  /// factory of control/laws/builtin_laws.hpp); required.
  std::shared_ptr<control::ControlLaw> law;
  double reference_scale = 1.0;    ///< [-]
  Vector3 reference_offset_m = Vector3::Zero();  ///< [m] in the slave's base frame
  /// No valid state for longer -> stop commanding (the plant's watchdog takes over) [s], > 0.
  double state_max_age_s = 0.05;
  /// No valid reference for longer -> safe hold: the law holds the slave where it was [s], > 0.
  double reference_max_age_s = 0.05;
  /// How far the writers' and the controller's run clocks may disagree [s], >= 0 (0 on one host):
  /// a state or reference older by its stamp than its max age plus this is rejected (too_old).
  double clock_uncertainty_s = 0;
  /// After a safe hold or a stop for a stale state, the target moves from where the slave was to the
  /// live reference over this long [s] (0: at once).
  double resume_ramp_s = 0.5;
  /// Delay compensation: the Krstic predictor's configuration (sample_time_s = the loop period).
  std::optional<control::PredictorConfig> predictor;
  bool use_state_age = true;       ///< add the state sample's age to the horizon
  double horizon_hysteresis_s = 0.001;  ///< set_delay_estimate moves the horizon only beyond this [s]
  /// Prediction-error correction (0 = off) [s]: the time constant of a first-order low-pass on
  /// e_k = x_k - rho_{k-w}, the measured state minus what was predicted for it w ticks ago; PD+G
  /// then acts on rho + e_filtered. It removes a steady model bias (e.g. wrong masses, hence
  /// gravity) that the open-loop prediction over the horizon cannot see (a filtered Smith-predictor
  /// correction).
  double correction_time_constant_s = 0.0;
  /// The robot id of the operator console the controller obeys (docs/bilateral.md, "Console");
  /// empty: it reads none. While the operator is not present, the clutch is pressed or the console is
  /// older than console_max_age_s, the slave is held (the safe hold); a clutch release re-indexes the
  /// offset so that the slave's target continues from where it was held.
  std::string console_robot_id;
  double console_max_age_s = 0.05;  ///< [s], > 0 when a console is read
  std::optional<SlavePortSettings> slave_port;  ///< with a two-port passivity method or a slave half
  /// The bilateral architecture's own slave half (wave variables; needs slave_port, a 3-joint robot):
  /// the controller follows its target instead of the mapped reference, which only places its start.
  std::shared_ptr<interaction::SlaveHalf> slave_half;
};

/// One computed command and what it was computed from.
struct Command {
  JointVector tau;                 ///< saturated to the model's limits [N m]
  JointVector qd, dqd;             ///< joint target [rad], [rad/s]
  JointVector q_used, dq_used;     ///< state the law acted on: the measured one, or the prediction rho
                                   ///< (plus the filtered prediction error with a correction)
  /// The law's CSV extras after this tick (control::ControlLaw::csv_values; state_feedback_integral:
  /// the integrator xi [rad s], linearized_integral: sigma [rad s]); empty for the other laws.
  JointVector xi;
  double horizon_s = 0;            ///< predictor horizon + state age used [s] (0 without predictor)
  control::TaskTarget target;      ///< task-space target in the slave's frame
  uint64_t state_sequence = 0;
  int64_t state_source_time_ns = 0;
  uint64_t reference_sequence = 0;
  int64_t reference_source_time_ns = 0;
};

class ControllerCore {
 public:
  ControllerCore(const robots::RobotModel& model, ControllerSettings settings);

  /// Offers a received joint state at controller time `now_s`, sent at `sent` (run clock); invalid
  /// ones, and those older by their stamp than state_max_age_s + clock_uncertainty_s (too_old), are
  /// counted and dropped.
  runtime::Rejection offer_state(const teleop_msg_JointState& state, double now_s, const runtime::SampleTime& sent = {});
  /// Offers a received task-space reference at controller time `now_s` [s], sent at `sent`; invalid
  /// ones, and those older than reference_max_age_s + clock_uncertainty_s, are counted and dropped.
  runtime::Rejection offer_reference(const teleop_msg_TaskState& reference, double now_s,
                                     const runtime::SampleTime& sent = {});
  /// Offers a received joint-space reference: position and velocity are qd [rad], dqd [rad/s]. It must
  /// name joint_reference_robot_id (the commanded robot by default), have its joint count, be finite, lie in the joint box plus the state
  /// margin (as states) and be no older than a task-space reference may be; otherwise it is counted
  /// and dropped. The task target of the command is then FK(qd), J(qd) dqd (for the log and the
  /// analysis).
  runtime::Rejection offer_joint_reference(const teleop_msg_JointState& reference, double now_s,
                                           const runtime::SampleTime& sent = {});

  /// Offers a received operator console at controller time `now_s`, sent at `sent`; one of another
  /// robot, with a non-finite or out-of-range scale or too old is counted and dropped. A clutch
  /// release (pressed, then not) re-indexes the reference offset by scale * (the master's tip at the
  /// press - its tip now), so the slave does not move when the clutch is let go.
  runtime::Rejection offer_console(const teleop_msg_OperatorConsole& console, double now_s,
                                   const runtime::SampleTime& sent = {});

  /// Offers the master port's ChannelPort (two-port passivity): its reported inflow becomes the
  /// slave port's budget. One of another robot, invalid, too old or reporting less energy than an
  /// earlier one (an inflow never decreases: out_of_range) is counted and dropped.
  runtime::Rejection offer_channel(const teleop_msg_ChannelPort& channel, double now_s,
                                   const runtime::SampleTime& sent = {});

  /// The command for time `now_s`, or nothing while there is no fresh state or no reference yet.
  /// While the reference is stale (its writer stalled or died) the law holds the slave at the
  /// position it had when the reference went stale (qd = that position, dqd = 0): a safe hold. When
  /// fresh samples return, the target ramps to the live reference over resume_ramp_s.
  /// @param now_stamp_ns  the controller's application clock [ns] (0: unknown, state age taken as 0)
  std::optional<Command> step(double now_s, int64_t now_stamp_ns = 0);

  /// A delay estimate for the predictor: the horizon [s] (clamped to max_horizon_s, applied when it
  /// moved by more than the hysteresis) and the clock offset of the state's writer relative to this
  /// controller's clock [s] (for the state age). Ignored without a predictor or if not finite.
  void set_delay_estimate(double horizon_s, double state_clock_offset_s);

  /// `ticks` control periods ran no step (skipped deadlines): the plant holds the last command over
  /// them, and the predictor records that (KrsticPredictor::hold_input).
  void skipped_ticks(int ticks);

  /// The predictor, if configured.
  const control::KrsticPredictor* predictor() const { return predictor_.get(); }
  int64_t horizon_changes() const { return horizon_changes_; }

  /// Freshness of the state and reference inputs (stale episodes, for the report).
  const runtime::StaleWatch& state_watch() const { return state_watch_; }
  const runtime::StaleWatch& reference_watch() const { return reference_watch_; }
  /// The inputs' last fresh/stale transition, once (StaleWatch::take_change).
  std::optional<bool> take_state_change() { return state_watch_.take_change(); }
  std::optional<bool> take_reference_change() { return reference_watch_.take_change(); }
  /// True while the reference is stale and the slave is held.
  bool holding() const { return holding_; }
  int64_t hold_entries() const { return hold_entries_; }
  int64_t hold_ticks() const { return hold_ticks_; }
  /// Ticks without a command because the state was stale.
  int64_t stale_state_ticks() const { return stale_state_ticks_; }

  /// With a console: its freshness, counters, the holds it caused and the clutch re-indexings.
  const runtime::StaleWatch& console_watch() const { return console_watch_; }
  const runtime::RejectionCounters& console_counters() const { return console_counters_; }
  int64_t console_hold_entries() const { return console_hold_entries_; }
  int64_t clutch_reindexes() const { return reindexes_; }
  /// The offset the clutch re-indexings added to reference_offset_m [m].
  const Vector3& clutch_offset_m() const { return clutch_offset_; }
  /// True while the console holds the slave (operator away, clutch pressed or console stale).
  bool console_holding() const { return console_holding_; }
  const runtime::RejectionCounters& state_counters() const { return state_counters_; }
  const runtime::RejectionCounters& reference_counters() const { return reference_counters_; }
  /// References whose mapped target was outside the slave's workspace (last target held).
  int64_t unreachable_references() const { return unreachable_; }
  int64_t saturated_commands() const { return saturated_; }
  /// Ticks whose law gave a non-finite torque because the model is undefined at the state (e.g. the
  /// 4B-SPM outside its assembled set): no command was sent.
  int64_t undefined_model_ticks() const { return undefined_model_; }
  /// The state feedback with integral action, if that is the law.
  const control::DiscreteStateFeedback* state_feedback() const { return law_->state_feedback(); }
  /// With a two-port passivity method: the slave port's observer and controller (its flow, budget,
  /// damper), the ChannelPort link's counters and freshness; nullptr / empty otherwise.
  const interaction::TwoPortTdpaSlave* slave_port() const { return slave_port_ ? &*slave_port_ : nullptr; }
  const runtime::RejectionCounters& channel_counters() const { return channel_counters_; }
  const runtime::StaleWatch& channel_watch() const { return channel_watch_; }
  /// The wave to send the master's end (a slave half's; 0 without one) [sqrt(W)].
  Vector3 outgoing_wave() const { return settings_.slave_half ? settings_.slave_half->outgoing_wave() : Vector3::Zero(); }
  const interaction::SlaveHalf* slave_half() const { return settings_.slave_half.get(); }
  /// The law this controller runs.
  const control::ControlLaw& law() const { return *law_; }

 private:
  const robots::RobotModel& model_;
  ControllerSettings settings_;
  runtime::JointBounds bounds_;
  // newest valid inputs
  bool have_state_ = false, have_reference_ = false;
  runtime::StaleWatch state_watch_;
  runtime::StaleWatch reference_watch_;
  runtime::AgeLimit state_age_limit_, reference_age_limit_;
  bool holding_ = false;
  JointVector hold_q_;
  int64_t hold_entries_ = 0, hold_ticks_ = 0, stale_state_ticks_ = 0;
  // resume ramp: from ramp_from_q_ at ramp_start_s_ to the live target over resume_ramp_s
  std::optional<double> ramp_start_s_;
  JointVector ramp_from_q_;
  bool stopped_for_state_ = false;
  void start_ramp(double now_s);
  control::JointTarget ramped(const control::JointTarget& live, double now_s);
  JointVector q_, dq_;
  uint64_t state_seq_ = 0;
  int64_t state_stamp_ = 0;
  control::TaskTarget reference_;
  uint64_t reference_seq_ = 0;
  int64_t reference_stamp_ = 0;
  std::optional<control::JointTarget> joint_target_;
  runtime::RejectionCounters state_counters_, reference_counters_;
  // the operator console
  runtime::StaleWatch console_watch_;
  runtime::AgeLimit console_age_limit_;
  runtime::RejectionCounters console_counters_;
  bool console_present_ = false, console_clutch_ = false, console_holding_ = false;
  int64_t console_hold_entries_ = 0, reindexes_ = 0;
  Vector3 raw_reference_ = Vector3::Zero();    ///< the last reference as received (before scale, offset) [m]
  Vector3 clutch_from_ = Vector3::Zero();      ///< raw_reference_ when the clutch was pressed [m]
  Vector3 clutch_offset_ = Vector3::Zero();    ///< the re-indexings so far [m]
  bool console_wants_hold(double now_s);
  // the slave port of a two-port passivity method
  std::optional<interaction::TwoPortTdpaSlave> slave_port_;
  runtime::StaleWatch channel_watch_;
  runtime::AgeLimit channel_age_limit_;
  runtime::RejectionCounters channel_counters_;
  double master_in_j_ = 0;                   ///< the master port's last reported inflow [J]
  std::optional<JointVector> last_command_;  ///< sent last tick: what the plant runs over this period
  uint64_t observed_state_seq_ = 0;          ///< the state whose period was booked last
  JointVector passive_command(const JointVector& tau);
  bool channel_fresh_ = false;
  Vector3 wave_in_ = Vector3::Zero();        ///< the master's last wave [sqrt(W)]
  void follow_slave_half();
  std::optional<Command> command_at(double now_s, int64_t now_stamp_ns);
  void map_reference();
  int64_t unreachable_ = 0;
  int64_t saturated_ = 0;
  int64_t undefined_model_ = 0;
  std::shared_ptr<control::ControlLaw> law_;
  std::unique_ptr<control::KrsticPredictor> predictor_;
  bool predictor_started_ = false;
  int64_t state_clock_offset_ns_ = 0;
  int64_t horizon_changes_ = 0;
  // prediction-error correction: past predictions by tick, and the filtered error
  std::vector<control::JointState> past_rho_;
  int64_t predicted_ticks_ = 0;
  control::JointState correction_;
  control::JointState corrected_rho(const control::JointState& rho, const control::JointState& x, int window);
};

}  // namespace teleop::controller
