#pragma once
/// Start-up design of the state feedback with integral action (seed 000 chapter 3) for any robot:
/// linearise at an operating point, choose K by pole placement (one 3-pole block per joint), by LQR
/// or take it as given, and check the result, continuous and as run at the loop's sample time.
/// Design time: dynamic Eigen matrices, allocates. What runs per tick is DiscreteStateFeedback.
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "control/design_kinds.hpp"
#include "control/state_space.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

/// One 3-pole block and the band its settling time is measured in.
struct PoleSetSpec {
  PoleSetKind kind = PoleSetKind::critically_damped;
  double ts_s = 2.5;       ///< design settling time [s] > 0
  double overshoot = 0.4;  ///< Mp (underdamped kinds only) [fraction], in (0, 1)
  double band = 0.05;      ///< settling band of the exact kinds and of the prediction, in (0, 1)
};

/// The 3 poles of `spec` [1/s]. @throws std::invalid_argument on values out of range
VectorXcd block_poles(const PoleSetSpec& spec);

/// Short name ("critically damped ts = 2.5 s", "underdamped ts = 2.50 s Mp = 0.40", ...).
std::string describe(const PoleSetSpec& spec);

/// Diagonal LQR weights, per joint, of the augmented state [q; dq; xi] and of u = tau.
struct LqrWeights {
  VectorXd q_position;  ///< on (q - q0)^2 [1/rad^2], >= 0
  VectorXd q_velocity;  ///< on dq^2 [s^2/rad^2], >= 0
  VectorXd q_integral;  ///< on xi^2 [1/(rad s)^2], >= 0
  VectorXd r;           ///< on tau^2 [1/(N m)^2], > 0
};

/// What to design (or to take as given).
struct StateFeedbackDesignSpec {
  /// pole_placement: place_poles_integral with `poles` repeated dof times; lqr: continuous lqr() on
  /// augment_integral(A, B, position_selector(dof)); given: K = `gains`, only checked.
  DesignMethod method = DesignMethod::pole_placement;
  PoleSetSpec poles;   ///< pole_placement
  LqrWeights lqr;      ///< lqr
  MatrixXd gains;      ///< given: dof x 3 dof, [Kq Kdq Kxi]
  VectorXd q0;         ///< operating point of the linearisation [rad] (robot overload; empty: zero)
};

/// A checked design, u = tau0 - Kq (q - q0) - Kdq dq - Kxi xi with xi' = qd - q.
struct StateFeedbackDesign {
  LinearModel plant;              ///< A, B of x = [q; dq] at the operating point
  VectorXd q0;                    ///< operating point [rad] (empty from the LinearModel overload)
  VectorXd tau0;                  ///< torque holding it, G(q0) [N m] (empty from the LinearModel overload)
  MatrixXd K;                     ///< dof x 3 dof [Kq Kdq Kxi]
  VectorXcd block_poles;          ///< the 3-pole block of one joint (pole placement only, else empty) [1/s]
  /// eig([A 0; -C 0] - [B; 0] K), sorted by real part then imaginary part [1/s].
  VectorXcd closed_loop_eigenvalues;
  /// Largest |eigenvalue| of the loop as DiscreteStateFeedback runs it on the ZOH plant at Ts [-], < 1.
  double discrete_spectral_radius = 0.0;
  /// settling_time(block_poles, band) [s] and overshoot(block_poles) [fraction]: the decoupled linear
  /// prediction of a step of one joint (pole placement only: with LQR or given gains there is no block).
  std::optional<double> predicted_settling_time_s, predicted_overshoot;
};

/// Designs K for the plant (A, B) of x = [q; dq] (n = 2 dof) and checks it: the continuous
/// augmented loop must be stable, and so must the discrete one at Ts (else the poles are too fast
/// for the loop rate).
/// @param Ts  sample time of the loop that will run it [s] > 0
/// @throws std::invalid_argument naming the reason (uncontrollable plant with its modes, LQR without
///         a stabilising solution, weights or gains of the wrong size, an unstable loop, ...)
StateFeedbackDesign design_state_feedback(const LinearModel& plant, const StateFeedbackDesignSpec& spec, double Ts);

/// The same for a robot, linearised by linearize(model, q0, 0, G(q0)); q0 = spec.q0 (empty: zero).
StateFeedbackDesign design_state_feedback(const robots::RobotModel& model, const StateFeedbackDesignSpec& spec,
                                          double Ts);

/// The DiscreteStateFeedback that runs `design` at Ts [s], with |tau_i| <= tau_max_i (anti-windup).
DiscreteStateFeedbackConfig feedback_config(const StateFeedbackDesign& design, double Ts,
                                            std::optional<VectorXd> tau_max = std::nullopt);

/// {"A", "B" (the linearised plant), "K": [[row], ...], "poles": [[re, im], ...] (closed loop),
///  "block_poles", "q0", "tau0", "discrete_spectral_radius", "predicted_settling_time_s",
///  "predicted_overshoot"} (absent ones null).
nlohmann::json to_json(const StateFeedbackDesign& design);

/// The plant, K, q0 and tau0 back from to_json() (what linear_step_response() needs; the poles and
/// predictions are not read). @throws std::invalid_argument naming a missing or inconsistent entry
StateFeedbackDesign design_from_json(const nlohmann::json& j);

}  // namespace teleop::control
