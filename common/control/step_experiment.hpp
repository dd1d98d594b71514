#pragma once
/// Step experiments of seed 000 chapter 4, offline (no DDS): step-response metrics of sampled
/// responses, and the 4B-SPM (nonlinear model, robots/spm4b.hpp) under the discrete state feedback
/// with integral action designed on its linearisation at theta = 0.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/state_feedback_design.hpp"
#include "control/state_space.hpp"
#include "robots/spm4b.hpp"

namespace teleop::control {

/// Step-response figures of a sampled multi-joint response, per joint.
struct StepMetrics {
  /// Time [s] from the step (t.front()) after which |q_i - target_i| stays within band |target_i - q0_i|;
  /// +infinity if the last sample is outside the band. The crossing is interpolated linearly between the
  /// last sample outside and the first inside. 0 for a joint whose step is zero.
  std::vector<double> settling_time_s;
  /// max over the samples of (q_i - target_i) / (target_i - q0_i), clamped at 0 [fraction of the step].
  std::vector<double> overshoot;
  /// |q_i - target_i| at the last sample [rad].
  std::vector<double> steady_state_error_rad;
  /// Every sample finite and every joint settled (finite settling time).
  bool stable = false;
  /// "settled", "not settled (joint 2 outside the band at the end)", "non-finite response", ...;
  /// run_spm4b_step() replaces it with "singularity at t = ... s" / "loss of assembly at t = ... s".
  std::string outcome;
};

/// Metrics of the step from q0 to q_target applied at t.front().
/// @param t       sample times [s], increasing, at least 2
/// @param q       q[k] = joint positions at t[k] [rad], each of size q0.size()
/// @param band    relative settling band, in (0, 1) (0.05: +/-5 % of the step)
/// @throws std::invalid_argument on sizes, non-increasing t, or band outside (0, 1)
StepMetrics step_metrics(const std::vector<double>& t, const std::vector<VectorXd>& q, const VectorXd& q0,
                         const VectorXd& q_target, double band = 0.05);

/// The linear closed loop's own prediction of a step: `design`'s discrete controller (DiscreteStateFeedback
/// at Ts) on the ZOH discretisation of its linearised plant (coupling included), from rest at q_start
/// towards q_target, for duration_s, measured like the experiment (step_metrics with `band`).
/// Deviations are taken about the design's operating point q0 (tau0 holds it).
/// @throws std::invalid_argument on sizes, Ts <= 0 or duration_s <= 0
StepMetrics linear_step_response(const StateFeedbackDesign& design, double Ts, const VectorXd& q_start,
                                 const VectorXd& q_target, double duration_s, double band = 0.05);

/// Controller designs of seed 000 chapter 3 (each 3-pole set repeated for the three joints).
using Spm4bDesign = PoleSetSpec;

/// One nonlinear step experiment and its linear prediction.
struct Spm4bStepResult {
  Spm4bDesign design;
  Eigen::Vector3d step = Eigen::Vector3d::Zero();  ///< target theta [rad] (the start is theta = 0)
  VectorXcd block_poles;  ///< the 3-pole set of one joint
  MatrixXd K;             ///< 3 x 9 gain [Kq Kdq Kxi] placed on the linearisation with integral action
  /// settling_time(block_poles, band) and overshoot(block_poles): the decoupled linear prediction.
  double predicted_settling_time_s = 0.0;
  double predicted_overshoot = 0.0;
  /// The same controller on the ZOH-discretised linearisation (coupling included) over the same window.
  StepMetrics linear;
  /// Nonlinear response: samples t[k] [s], theta[k] [rad], torques tau[k] applied from t[k] [N m]
  /// (tau has one sample fewer than t), and the simulator's inverse condition of A at t[k].
  std::vector<double> t;
  std::vector<VectorXd> theta;
  std::vector<VectorXd> tau;
  std::vector<double> inverse_condition;
  StepMetrics metrics;  ///< of (t, theta); outcome names a singularity / loss of assembly if flagged
  robots::spm4b::StepStatus status = robots::spm4b::StepStatus::kOk;  ///< the simulator's last status
  double stop_time_s = -1.0;  ///< time the simulator flagged a singularity / loss of assembly; < 0 if never
  double min_inverse_condition = 1.0;  ///< smallest sigma_min(A) / sigma_max(A) seen
};

/// Seed 000 chapter 4 experiment: linearise the 4B-SPM at theta = 0 (linearize_named("spm4b")), place the 9
/// poles (block_poles three times) with integral action (design_state_feedback), run DiscreteStateFeedback at
/// Ts in the loop of Spm4bSimulator (its 4th-order step at Ts, torques held over each step) from rest at theta = 0 towards
/// `step` for duration_s, and measure the response. The run stops at the first singularity / loss of assembly.
/// @throws std::invalid_argument on duration_s <= 0, Ts <= 0 or an invalid design
Spm4bStepResult run_spm4b_step(const Spm4bDesign& design, const Eigen::Vector3d& step, double duration_s = 10.0,
                               double Ts = 1e-3);

}  // namespace teleop::control
