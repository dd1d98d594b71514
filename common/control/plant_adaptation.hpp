#pragma once
/// What a predictor learns about its plant from the plant's measured state and the torque that was
/// actually applied to it (the input committed one horizon earlier), DDS-free. Two methods
/// (docs/predictor.md, "Robustness to model error"):
///
/// - DisturbanceObserver: a lumped torque mismatch d, H(q) ddq + C dq + G + tau_f(dq) = u + d, estimated
///   from the one-tick prediction error of the model (the discrete form of a velocity/momentum
///   disturbance observer, Ohnishi et al. 1996, De Luca et al. 2006): with the model's one-step
///   prediction dq^ (itself including d^), d^ += (Ts / T) H(q) (dq - dq^) / Ts, a first-order
///   convergence with time constant T to a constant d.
/// - ParameterIdentifier: the model is linear in theta = [s; b; c] (s the mass scale of H, C, G as
///   robots::ScaledMassModel applies it; b, c per-joint viscous and Coulomb friction, the plant's
///   tanh-smoothed shape):
///     u = s (H0 ddq + C0 dq + G0) + diag(dq) b + diag(tanh(dq / v_s)) c.
///   With p0 = H0 dq and dH0/dt = C0 + C0^T (the model's Christoffel C), H0 ddq + C0 dq = dp0/dt -
///   C0^T dq: over one sample (u held) u = s ((p0_k - p0_{k-1}) / Ts + beta) + b dq + c tanh with
///   beta = G0 - C0^T dq and the interval's mid values (trapezoid), and both sides pass the same
///   first-order low-pass, so no acceleration is formed and the momentum difference is smoothed
///   (the momentum form of the filtered regressor, Slotine & Li 1987, Spong et al. 2006, ch. 8). theta
///   is estimated by recursive least squares with exponential forgetting (Ljung 1999, sect. 11.2),
///   bounded, with no update on non-finite data and no forgetting while the covariance is at its prior
///   (no wind-up without excitation).
///
/// Both are updated once per control tick with one observed plant interval (x_prev -> x_now under u)
/// and never allocate.
#include <cstdint>

#include "core/types.hpp"
#include "robots/friction.hpp"
#include "robots/integrators.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

/// The model correction the predictor integrates with:
///   ddq = forward_dynamics(q, dq, (u + d - tau_f(dq)) / s)  (the nominal model: s = 1, d = 0).
struct ModelCorrection {
  double mass_scale = 1.0;       ///< s [-]
  JointVector disturbance;       ///< d [N m] (empty = zero)
  robots::JointFriction friction;  ///< tau_f of the prediction's model
};

/// ddq of the corrected model [rad/s^2] (size dof).
JointVector corrected_dynamics(const robots::RobotModel& model, const ModelCorrection& c, const JointVector& q,
                               const JointVector& dq, const JointVector& u);

/// One RK4 step of the corrected model over dt_s with u held.
robots::JointState corrected_rk4(const robots::RobotModel& model, const ModelCorrection& c,
                                 const robots::JointState& x, const JointVector& u, double dt_s);

/// Lumped torque-mismatch observer (see the file comment).
class DisturbanceObserver {
 public:
  /// @param time_constant_s  T > 0 [s]: the observer's convergence time constant
  /// @param max_torque       |d^_i| is clamped to this [N m] (e.g. the model's tau_max)
  /// @throws std::invalid_argument if T <= 0 or the sample time <= 0.
  DisturbanceObserver(int dof, double sample_time_s, double time_constant_s, const JointVector& max_torque);

  /// One observed interval: the plant went from x_prev to x_now under u over one sample. `c` is the
  /// model the predictor uses (its disturbance is replaced by the estimate). Non-finite data: ignored.
  void update(const robots::RobotModel& model, ModelCorrection& c, const robots::JointState& x_prev,
              const robots::JointState& x_now, const JointVector& u);
  const JointVector& estimate() const { return d_; }  ///< d^ [N m]
  void reset() { d_.setZero(); }

 private:
  double ts_, gain_;
  JointVector d_, max_;
};

/// Recursive least squares on the filtered momentum regressor (see the file comment).
class ParameterIdentifier {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 1 + 2 * kMaxJoints, 1>;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 1 + 2 * kMaxJoints,
                               1 + 2 * kMaxJoints>;
  struct Settings {
    double sample_time_s = 1e-3;      ///< Ts [s], > 0
    double filter_bandwidth_rad_s = 20;  ///< lambda of the regressor filter [rad/s], > 0
    double forgetting_time_s = 5;     ///< RLS memory Ts / (1 - mu) [s], > 0
    double coulomb_smoothing_velocity = 0.01;  ///< v_s of the identified tanh Coulomb term [rad/s]
    double mass_scale_min = 0.5, mass_scale_max = 2.0;  ///< bounds on s [-]
    /// Torque residual the least squares expect [N m] (its weight: 1 / noise^2), > 0.
    double torque_noise_n_m = 1e-3;
    /// A row whose innovation exceeds this many of its expected standard deviations is not used
    /// (an end stop, a collision, an input that was not the one assumed) [-], > 0.
    double gate = 4;
  };
  /// @param prior  the model's own parameters (s = 1 and the friction it assumes): the start and the
  ///               centre of the prior covariance
  /// @throws std::invalid_argument on a non-positive Ts, lambda or forgetting time.
  ParameterIdentifier(int dof, const Settings& settings, const robots::JointFriction& prior);

  /// One observed interval (x_prev -> x_now under u over one sample); writes the estimate into `c`
  /// (mass scale and friction). Non-finite data or estimate: no update.
  void update(const robots::RobotModel& model, ModelCorrection& c, const robots::JointState& x_prev,
              const robots::JointState& x_now, const JointVector& u);
  const Vector& theta() const { return theta_; }  ///< [s; b (N m s/rad); c (N m)]
  int64_t updates() const { return updates_; }
  int64_t rejected_rows() const { return rejected_; }  ///< rows refused by the innovation gate
  /// Back to the prior (estimate and covariance) and empty filters.
  void reset();

 private:
  int dof_;
  Settings s_;
  Vector theta0_, theta_, sigma0_;
  Matrix p_;
  double mu_, r2_, trace0_ = 0;
  JointVector rf_, vf_, tf_, uf_;  // the filtered interval balance
  bool primed_ = false;
  int64_t updates_ = 0, rejected_ = 0;
  void write(ModelCorrection& c) const;
};

}  // namespace teleop::control
