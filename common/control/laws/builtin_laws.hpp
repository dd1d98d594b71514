#pragma once
/// The built-in laws' own settings (what each entry's parse() makes of its `control` section, read
/// back by its builder), their factories, and what the law files share: the state-feedback design
/// section (seed 000 chapter 3: pole placement, LQR or given gains) that every law designed on a
/// linearisation reads.
#include <memory>
#include <string>
#include <vector>

#include "config/scenario.hpp"
#include "config/schema_node.hpp"
#include "control/control_law.hpp"
#include "control/design_kinds.hpp"
#include "control/state_feedback_design.hpp"

namespace teleop::config {
class Fields;
}

namespace teleop::control::laws {

/// `law: pd_gravity_literal` and `law: pd_gravity_tracking` (seed 002 eq. 2.2).
struct PdGravitySettings : config::LawSettings {
  std::vector<double> kp_nm_per_rad;   ///< per joint [N m/rad], > 0
  std::vector<double> kd_nms_per_rad;  ///< per joint [N m s/rad], >= 0
};

/// The design keys of a state-feedback section: designed at start-up on the robot's linearisation
/// at `operating_point` (pole placement or LQR), or given as `gains`.
struct StateFeedbackDesignConfig {
  /// `design:` (`gains:` given: DesignMethod::given); the enums and their names are the design code's.
  DesignMethod design = DesignMethod::pole_placement;
  PoleSetKind poles = PoleSetKind::critically_damped;  ///< the 3-pole block placed once per joint
  double settling_time_s = 0.0;       ///< ts of the block [s] > 0 (pole_placement)
  double overshoot = 0.0;             ///< Mp in (0, 1) (underdamped kinds only; 0 otherwise)
  double band = 0.05;                 ///< settling band of the exact kinds and of the prediction, (0, 1)
  std::vector<double> operating_point;  ///< q0 [rad] of the linearisation; default the robot's initial_q
  // lqr: diagonal weights per joint of [q - q0; dq; xi] and of tau
  std::vector<double> lqr_q_position;  ///< [1/rad^2] >= 0
  std::vector<double> lqr_q_velocity;  ///< [s^2/rad^2] >= 0
  std::vector<double> lqr_q_integral;  ///< [1/(rad s)^2] >= 0
  std::vector<double> lqr_r;           ///< [1/(N m)^2] > 0
  /// given: K = [Kq Kdq Kxi], dof rows of 3 dof entries [N m/rad, N m s/rad, N m/(rad s)].
  std::vector<std::vector<double>> gains;
};

/// `law: state_feedback_integral` (seed 000 chapter 3): its section is the design keys.
struct StateFeedbackIntegralSettings : config::LawSettings {
  StateFeedbackDesignConfig design;
};

/// `law: computed_torque`: e'' + Kd e' + Kp e = 0 with gains per joint, either explicit or
/// critically damped with the exact settling time.
struct ComputedTorqueSettings : config::LawSettings {
  double settling_time_s = 0.0;       ///< > 0: Kp = w^2, Kd = 2 w for ts; 0: kp, kd given
  double band = 0.05;                 ///< settling band of settling_time_s, (0, 1)
  std::vector<double> kp_per_s2;      ///< per joint [1/s^2] > 0 (when settling_time_s is 0)
  std::vector<double> kd_per_s;       ///< per joint [1/s] >= 0
};

/// PD+G (seed 002 eq. 2.2): pd_gravity(form, gains, ...) + G(q) of `model` (kept by reference).
/// @throws std::invalid_argument unless both gains have one entry per joint
std::unique_ptr<ControlLaw> make_pd_gravity_law(const robots::RobotModel& model, PdForm form, PdGains gains);
/// State feedback with integral action (seed 000 chapter 3), run by DiscreteStateFeedback.
/// @throws std::invalid_argument from DiscreteStateFeedback's checks
std::unique_ptr<ControlLaw> make_state_feedback_law(const DiscreteStateFeedbackConfig& config);
/// Computed torque with gains `gains` on `model` (kept by reference), ddqd = 0.
/// @throws std::invalid_argument unless both gains have one entry per joint
std::unique_ptr<ControlLaw> make_computed_torque_law(const robots::RobotModel& model, ComputedTorqueGains gains);

/// The design keys of a state-feedback section (operating_point; design pole_placement | lqr with
/// poles, settling_time_s, overshoot, band or lqr; or gains) for `robot`, shared by the laws
/// designed on a linearisation. The caller reads its other keys; the loader finishes `f`.
StateFeedbackDesignConfig parse_state_feedback_design(config::Fields& f, const config::RobotConfig& robot);
/// The schema of those keys, as parse_state_feedback_design() reads them.
std::vector<config::schema::Node> state_feedback_design_schema();

/// A joint vector of a config list.
JointVector joint_vector(const std::vector<double>& v);

/// The design spec of a state-feedback design section (q0 = its operating point).
StateFeedbackDesignSpec design_spec(const StateFeedbackDesignConfig& c);

/// `design_state_feedback(plant, spec, Ts)` whose failure is a config::ScenarioError
/// "<where>: the <law> design failed: <why>".
StateFeedbackDesign checked_design(const LinearModel& plant, const StateFeedbackDesignSpec& spec, double Ts,
                                   const std::string& where, const std::string& law);

}  // namespace teleop::control::laws
