#pragma once
/// Krstic input-delay predictor (seed 002 section 3.3, eqs. 3.1-3.17), DDS-free.
///
/// Plant with an input delay h:  dx/dt = f(x, u(t - h)) = f0(x) + f1(x) u(t - h),  x = [q; dq],
///   f0(x) = [dq; -H(q)^-1 (C(q, dq) dq + G(q))],  f1(x) = [0; H(q)^-1]      (eqs. 3.6-3.13)
/// Predictor feedback:  u(t) = k(rho(t)),
///   rho(t) = x(t) + integral_{t-h}^{t} f(rho(theta), u(theta)) dtheta        (eqs. 3.1-3.2)
/// rho(t) is the prediction of x(t + h). Discretely (tick k, sample time Ts, h = n Ts, inputs held
/// over one sample): u_i acts on the plant over [t_{i+n}, t_{i+n+1}), starting from the state
/// rho_i = x^(t_i + h), so
///   rectangle (eq. 3.17):  rho_k = x_k + Ts sum_{i=k-n}^{k-1} f(rho_i, u_i)
///   trapezoid:             rho_k = x_k + Ts/2 sum_{i=k-n}^{k-1} [f(rho_i, u_i) + f(rho_{i+1}, u_i)]
///                          (the newest interval's right end rho_k by one Heun step)
///   forward integration:   rho_k = RK4 of the model from x_k over u_{k-n}, ..., u_{k-1}
/// The incremental modes keep the window sum and add the newest / drop the oldest term each tick,
/// so a tick costs O(1) in n; the forward mode costs O(n) and is the accuracy reference.
/// See docs/predictor.md.
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "control/pd_gravity.hpp"
#include "control/plant_adaptation.hpp"
#include "core/enum_names.hpp"
#include "core/types.hpp"
#include "robots/friction.hpp"
#include "robots/integrators.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control {

using robots::JointState;

/// How the integral of eq. 3.2 is evaluated.
enum class PredictorMode {
  incremental_rectangle,  ///< eq. 3.17 as printed: left rectangle rule, O(1) per tick
  incremental_trapezoid,  ///< trapezoid rule in the same incremental scheme, O(1) per tick
  forward_integration,    ///< RK4 of the model over the horizon, O(n) per tick (exact reference)
  /// The forward integration spread over ticks: each tick advances the prediction by one RK4 step
  /// with the newest input (open loop) and a background integration from a recent measurement by
  /// `amortized_steps_per_tick` steps; when it has caught up it replaces the prediction. O(1) per
  /// tick in n; the measurement behind the prediction is at most ~n / (steps - 1) ticks old.
  forward_amortized,
};

/// The modes' names in scenario files (`predictor.mode`), logs and loop.json: one table.
constexpr auto enum_names(PredictorMode) {
  using M = PredictorMode;
  return std::array{EnumName{M::incremental_rectangle, "incremental_rectangle"},
                    EnumName{M::incremental_trapezoid, "incremental_trapezoid"},
                    EnumName{M::forward_integration, "forward_integration"},
                    EnumName{M::forward_amortized, "forward_amortized"}};
}

/// to_name(mode): "incremental_rectangle", "incremental_trapezoid", ...
inline std::string_view to_string(PredictorMode mode) { return to_name(mode); }

/// What the predictor learns about the plant from its measured state and the inputs that reached it
/// (control/plant_adaptation.hpp; docs/predictor.md, "Robustness to model error").
enum class PredictorAdaptation {
  none,                  ///< the model as given (open loop over the horizon)
  disturbance_observer,  ///< a lumped torque mismatch d^, held constant over the horizon
  identification,        ///< mass scale and per-joint viscous / Coulomb friction by RLS
};

constexpr auto enum_names(PredictorAdaptation) {
  using A = PredictorAdaptation;
  return std::array{EnumName{A::none, "none"}, EnumName{A::disturbance_observer, "disturbance_observer"},
                    EnumName{A::identification, "identification"}};
}

/// Predictor parameters (validated by the KrsticPredictor constructor).
struct PredictorConfig {
  double sample_time_s = 1e-3;  ///< Ts: one control tick [s], > 0
  double horizon_s = 0.0;       ///< h: the input delay to compensate [s], 0 <= h <= max_horizon_s
  /// Bound on h + state age [s]: sizes the ring buffers once, at construction (no heap afterwards).
  double max_horizon_s = 1.0;
  PredictorMode mode = PredictorMode::incremental_trapezoid;
  /// Replace the running window sum by a subtraction-free sum once per window length (O(1) per
  /// tick, see docs/predictor.md), so rounding drift of the add/subtract scheme stays bounded.
  bool drift_guard = true;
  /// Joint friction of the plant as the predictor models it (default: none, the printed model):
  /// f(x, u) = [dq; H^-1 (u - tau_f(dq) - C dq - G)]. Over a long horizon unmodelled friction
  /// dominates the prediction error (docs/predictor.md).
  robots::JointFriction friction;
  /// forward_amortized: RK4 steps of the background integration per tick, >= 2. A tick costs
  /// min(steps, n) + 1 RK4 steps; the measurement behind the prediction is up to about
  /// 2 n / (steps - 1) ticks old. The default 5 makes a tick cost the same at any h >= 5 ms (six RK4
  /// steps, what the exact forward integration over 5 ms costs); docs/predictor.md has the
  /// accuracy this trades against a larger budget.
  int amortized_steps_per_tick = 5;
  /// forward_amortized: false = a horizon change does not rebuild the prediction at once; the
  /// next background integration anchors with the new window (no re-anchoring at every change of
  /// a jittery estimate). The other modes always rebuild.
  bool rebuild_on_horizon_change = false;
  PredictorAdaptation adaptation = PredictorAdaptation::none;
  /// disturbance_observer: its convergence time constant [s], > 0.
  double observer_time_constant_s = 0.05;
  /// identification: the least squares' memory (forgetting time) [s], > 0.
  double identification_forgetting_time_s = 5.0;
};

/// Discrete Krstic predictor around a RobotModel (the controller's model of the plant).
///
/// One control tick is exactly:  rho = predict(x_now, age);  u = k(rho) (any base law, saturated
/// by the caller if the actuators are);  commit_input(u) with the input actually sent.
/// If a tick calls predict() without commit_input(), the next predict() commits the last input
/// again (the plant holds it). The model is held by reference and must outlive the predictor.
/// predict() and commit_input() never allocate and never throw except on programming errors
/// (wrong sizes, commit without predict).
class KrsticPredictor {
 public:
  /// @throws std::invalid_argument naming the field on Ts <= 0, h < 0, h > max_horizon_s.
  KrsticPredictor(const robots::RobotModel& model, const PredictorConfig& config);

  /// Forgets the history. The inputs before the first tick are taken as u_hold (size dof, e.g.
  /// G(q0) or zero: what the plant's delay line holds at start); the window is then initialised
  /// by integrating the model from the first state (the initial condition of eq. 3.3).
  void reset(const JointVector& u_hold);

  /// rho(t): the prediction of the plant state at t + h (+ age_s), i.e. when the input committed
  /// at this tick reaches the plant.
  /// @param x_now  measured plant state (sizes dof)
  /// @param age_s  how long ago x_now was measured [s] (>= 0): the horizon becomes h + age_s,
  ///               rounded to samples and clamped to max_horizon_s (counted in clamped_ticks()).
  JointState predict(const JointState& x_now, double age_s = 0.0);

  /// Records u (size dof) as the input sent at this tick. @throws std::logic_error if predict()
  /// was not called since the last commit.
  void commit_input(const JointVector& u);

  /// Ticks that ran no control step (skipped deadlines of an overrunning loop): the plant held the
  /// last input over them, so it is recorded `ticks` more times. The incremental modes rebuild
  /// their window at the next predict(); the forward modes just keep the inputs.
  void hold_input(int ticks);

  /// Changes the horizon at run time (n = round(h / Ts)); the next predict() rebuilds the window
  /// from the stored inputs by one forward integration (O(n) once) and recomputes the sum.
  /// @throws std::invalid_argument if h < 0 or h > max_horizon_s.
  void set_horizon(double horizon_s);

  double horizon_s() const { return horizon_s_; }
  int horizon_samples() const { return n_; }            ///< n = round(h / Ts)
  int window_samples() const { return last_window_; }   ///< n + age samples used by the last predict()
  int max_samples() const { return max_samples_; }
  double sample_time_s() const { return ts_; }
  PredictorMode mode() const { return mode_; }
  const robots::RobotModel& model() const { return model_; }

  /// The running window sum of the incremental modes (zero in forward mode) [state units].
  const JointState& window_sum() const { return sum_; }
  /// The same sum recomputed from the stored terms (O(n); for tests and diagnostics).
  JointState window_sum_exact() const;

  int64_t ticks() const { return k_; }                    ///< committed ticks since reset()
  int64_t resyncs() const { return resyncs_; }            ///< drift-guard replacements of the sum
  int64_t rebuilds() const { return rebuilds_; }          ///< window rebuilds (start, horizon change)
  int64_t clamped_ticks() const { return clamped_; }      ///< ticks whose h + age exceeded the max
  int64_t held_ticks() const { return held_; }            ///< ticks recorded by hold_input()
  int64_t reanchors() const { return reanchors_; }        ///< forward_amortized: predictions re-anchored
  /// Episodes of non-finite or exploding predictions: each prediction of one is replaced by a rebuild
  /// from the newest measured state (at most one per window; otherwise, or if that fails too, by the
  /// measured state itself), and the adaptation restarts from its prior.
  int64_t recoveries() const { return recoveries_; }
  PredictorAdaptation adaptation() const { return adaptation_; }
  /// The model the prediction integrates (the adaptation's estimate; nominal without one, and for
  /// identification while the estimate predicts the plant worse than the nominal model).
  const ModelCorrection& correction() const { return corr_; }

  /// f(x, u) = f0(x) + f1(x) u = [dq; H^-1 (u - tau_f(dq) - C dq - G)] of the model.
  JointState flow(const JointState& x, const JointVector& u) const;

 private:
  const robots::RobotModel& model_;
  double ts_;
  double horizon_s_;
  int n_ = 0;
  int max_samples_ = 0;
  int cap_ = 0;  // ring capacity (max_samples_ + 2)
  PredictorMode mode_;
  bool drift_guard_;
  robots::JointFriction friction_;

  std::vector<JointVector> inputs_;  // u_i at slot i % cap_
  std::vector<JointState> terms_;    // quadrature term of interval i at slot i % cap_
  JointVector u_hold_;
  JointVector last_u_;
  JointState rho_;          // rho_k of the current tick
  JointState pending_f_;    // trapezoid: f(rho_{k-1}, u_{k-1})
  bool has_pending_ = false;

  int64_t k_ = 0;          // index of the current tick
  int64_t lo_ = 0;         // window of complete terms [lo_, hi_]
  int64_t hi_ = -1;
  int64_t valid_lo_ = 0;   // oldest term index valid for the current horizon
  JointState sum_;         // sum of terms [lo_, hi_]
  JointState shadow_;      // drift guard: sum of terms pushed since checkpoint_
  int64_t checkpoint_ = 0;
  bool need_rebuild_ = true;
  bool awaiting_commit_ = false;
  int last_window_ = 0;
  int64_t resyncs_ = 0, rebuilds_ = 0, clamped_ = 0, held_ = 0, reanchors_ = 0, recoveries_ = 0;
  // adaptation: the model correction and the last observed plant state (x, its first input index)
  PredictorAdaptation adaptation_;
  ModelCorrection corr_;
  std::optional<DisturbanceObserver> observer_;
  std::optional<ParameterIdentifier> identifier_;
  JointState prev_x_;
  int64_t prev_first_ = 0;
  int64_t last_recovery_rebuild_ = INT64_MIN / 2;
  bool has_prev_ = false;
  bool in_recovery_ = false;
  void observe(const JointState& x_now, int64_t first);
  bool plausible(const JointState& rho) const;
  void recover(const JointState& x_now, int window);
  void reset_adaptation();
  // identification: its estimate, and the one-tick prediction errors of it and of the nominal model
  static constexpr double kValidationTimeS = 1.0;
  ModelCorrection identified_;
  double error_identified_ = 0, error_nominal_ = 0;
  void validate_and_identify(const JointState& x_now, const JointVector& u);
  // forward_amortized
  int steps_per_tick_ = 5;
  bool rebuild_on_horizon_change_ = false;
  JointState chain_;       // open-loop prediction for the next tick: RK4(rho_k, u_k)
  bool job_active_ = false;
  JointState job_state_;   // background integration from a measurement ...
  int64_t job_next_ = 0;   // ... next input index it integrates

  const JointVector& input(int64_t i) const;
  /// Ring slot of index i (indices before the first tick are negative).
  size_t slot(int64_t i) const { return static_cast<size_t>(((i % cap_) + cap_) % cap_); }
  const JointState& term(int64_t i) const { return terms_[slot(i)]; }
  void push_term(int64_t i, const JointState& t);
  void move_window_start(int64_t new_lo);
  void guard_check();
  JointState rebuild(const JointState& x_now, int window);
  JointState rk4(const JointState& x, const JointVector& u) const;
};

/// A base law k(rho): the torque [N m] (size dof) to send for the predicted state rho.
using BaseLaw = std::function<JointVector(const JointState& rho)>;

/// PD+G on the predicted state (pluggable base law for PredictiveController): the reference is set
/// each tick by the caller; G is the controller's model at the predicted q.
class PdGravityLaw {
 public:
  PdGravityLaw(const robots::RobotModel& model, PdForm form, PdGains gains)
      : model_(model), form_(form), gains_(std::move(gains)) {}
  void set_reference(const JointVector& qd, const JointVector& dqd) { qd_ = qd; dqd_ = dqd; }
  JointVector operator()(const JointState& rho) const {
    return pd_gravity(form_, gains_, rho.q, rho.dq, qd_, dqd_, model_.gravity(rho.q));
  }

 private:
  const robots::RobotModel& model_;
  PdForm form_;
  PdGains gains_;
  JointVector qd_, dqd_;
};

/// u(t) = sat(k(rho(t))): a predictor around any base law (eq. 3.1).
class PredictiveController {
 public:
  /// @param saturate  clamp u to the model's tau_max before sending and committing it
  PredictiveController(const robots::RobotModel& model, const PredictorConfig& config, BaseLaw law,
                       bool saturate = true)
      : predictor_(model, config), law_(std::move(law)), saturate_(saturate) {}

  /// One tick: predicts, evaluates the base law, commits and returns the input to send [N m].
  JointVector update(const JointState& x_now, double age_s = 0.0) {
    last_rho_ = predictor_.predict(x_now, age_s);
    JointVector u = law_(last_rho_);
    if (saturate_) u = predictor_.model().saturate(u);
    predictor_.commit_input(u);
    return u;
  }
  KrsticPredictor& predictor() { return predictor_; }
  const JointState& last_prediction() const { return last_rho_; }

 private:
  KrsticPredictor predictor_;
  BaseLaw law_;
  bool saturate_;
  JointState last_rho_;
};

}  // namespace teleop::control
