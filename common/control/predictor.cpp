#include "control/predictor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::control {
namespace {

JointState zero_state(int dof) { return {JointVector::Zero(dof), JointVector::Zero(dof)}; }

void add_to(JointState& a, const JointState& b) {
  a.q += b.q;
  a.dq += b.dq;
}
void sub_from(JointState& a, const JointState& b) {
  a.q -= b.q;
  a.dq -= b.dq;
}
JointState plus(const JointState& a, const JointState& b, double s = 1.0) {
  return {a.q + s * b.q, a.dq + s * b.dq};
}
// s (a + b)
JointState scaled_sum(double s, const JointState& a, const JointState& b) {
  return {s * (a.q + b.q), s * (a.dq + b.dq)};
}

int samples(double t_s, double ts) { return static_cast<int>(std::lround(t_s / ts)); }

}  // namespace

KrsticPredictor::KrsticPredictor(const robots::RobotModel& model, const PredictorConfig& c)
    : model_(model),
      ts_(c.sample_time_s),
      horizon_s_(c.horizon_s),
      mode_(c.mode),
      drift_guard_(c.drift_guard),
      friction_(c.friction),
      steps_per_tick_(c.amortized_steps_per_tick) {
  adaptation_ = c.adaptation;
  rebuild_on_horizon_change_ = c.rebuild_on_horizon_change;
  if (c.amortized_steps_per_tick < 2) {
    throw std::invalid_argument("KrsticPredictor: amortized_steps_per_tick must be >= 2, got " +
                                std::to_string(c.amortized_steps_per_tick));
  }
  if (!(c.sample_time_s > 0.0)) {
    throw std::invalid_argument("KrsticPredictor: sample_time_s must be > 0 s");
  }
  if (!(c.max_horizon_s >= 0.0) || !std::isfinite(c.max_horizon_s)) {
    throw std::invalid_argument("KrsticPredictor: max_horizon_s must be finite and >= 0 s");
  }
  if (!(c.horizon_s >= 0.0) || c.horizon_s > c.max_horizon_s) {
    throw std::invalid_argument("KrsticPredictor: horizon_s must be in [0, max_horizon_s = " +
                                std::to_string(c.max_horizon_s) + "] s");
  }
  corr_.friction = c.friction;
  if (adaptation_ == PredictorAdaptation::disturbance_observer) {
    if (!(c.observer_time_constant_s > 0))
      throw std::invalid_argument("KrsticPredictor: observer_time_constant_s must be > 0 s");
    observer_.emplace(model_.dof(), ts_, c.observer_time_constant_s, model_.limits().tau_max);
  } else if (adaptation_ == PredictorAdaptation::identification) {
    if (!(c.identification_forgetting_time_s > 0))
      throw std::invalid_argument("KrsticPredictor: identification_forgetting_time_s must be > 0 s");
    ParameterIdentifier::Settings s;
    s.sample_time_s = ts_;
    s.forgetting_time_s = c.identification_forgetting_time_s;
    if (c.friction.coulomb_smoothing_velocity > 0) s.coulomb_smoothing_velocity = c.friction.coulomb_smoothing_velocity;
    identifier_.emplace(model_.dof(), s, c.friction);
  }
  max_samples_ = samples(c.max_horizon_s, ts_);
  n_ = samples(c.horizon_s, ts_);
  cap_ = max_samples_ + 2;
  const int dof = model_.dof();
  inputs_.assign(static_cast<size_t>(cap_), JointVector::Zero(dof));
  terms_.assign(static_cast<size_t>(cap_), zero_state(dof));
  reset(JointVector::Zero(dof));
}

void KrsticPredictor::reset(const JointVector& u_hold) {
  if (u_hold.size() != model_.dof()) {
    throw std::invalid_argument("KrsticPredictor::reset: u_hold must have size " + std::to_string(model_.dof()));
  }
  const int dof = model_.dof();
  u_hold_ = u_hold;
  last_u_ = u_hold;
  rho_ = zero_state(dof);
  pending_f_ = zero_state(dof);
  has_pending_ = false;
  k_ = 0;
  lo_ = 0;
  hi_ = -1;
  valid_lo_ = 0;
  sum_ = zero_state(dof);
  shadow_ = zero_state(dof);
  checkpoint_ = 0;
  need_rebuild_ = true;
  awaiting_commit_ = false;
  last_window_ = 0;
  resyncs_ = rebuilds_ = clamped_ = held_ = reanchors_ = recoveries_ = 0;
  chain_ = zero_state(dof);
  job_active_ = false;
  last_recovery_rebuild_ = INT64_MIN / 2;
  in_recovery_ = false;
  reset_adaptation();
}

void KrsticPredictor::validate_and_identify(const JointState& x_now, const JointVector& u) {
  // Model validation: the identified model is used only while its one-tick velocity prediction of
  // the plant is better on average (over ~1 s) than the nominal model's; an input that was not the
  // one assumed (a jittery link) or poor excitation can bias the estimate.
  const ModelCorrection nominal{1.0, JointVector::Zero(model_.dof()), friction_};
  const double e_id = (corrected_rk4(model_, identified_, prev_x_, u, ts_).dq - x_now.dq).squaredNorm();
  const double e_nom = (corrected_rk4(model_, nominal, prev_x_, u, ts_).dq - x_now.dq).squaredNorm();
  if (std::isfinite(e_id) && std::isfinite(e_nom)) {
    const double a = std::min(1.0, ts_ / kValidationTimeS);
    error_identified_ += a * (e_id - error_identified_);
    error_nominal_ += a * (e_nom - error_nominal_);
  }
  identifier_->update(model_, identified_, prev_x_, x_now, u);
  corr_ = error_identified_ < error_nominal_ ? identified_ : nominal;
}

void KrsticPredictor::reset_adaptation() {
  corr_.mass_scale = 1.0;
  corr_.disturbance = JointVector::Zero(model_.dof());
  corr_.friction = friction_;
  identified_ = corr_;
  error_identified_ = error_nominal_ = 0;
  if (observer_) observer_->reset();
  if (identifier_) identifier_->reset();
  has_prev_ = false;
}

void KrsticPredictor::observe(const JointState& x_now, int64_t first) {
  // x_now ended the plant interval of input first - 1; with the previous state one interval before,
  // that input and the two states are one observation of the plant.
  const bool one_interval = has_prev_ && first == prev_first_ + 1 && prev_first_ >= 0;
  if (one_interval) {
    const JointVector& u = input(prev_first_);
    if (observer_) observer_->update(model_, corr_, prev_x_, x_now, u);
    if (identifier_) validate_and_identify(x_now, u);
  }
  if (!has_prev_ || first != prev_first_) {  // a repeated (stale) state is no new observation
    prev_x_ = x_now;
    prev_first_ = first;
    has_prev_ = true;
  }
}

bool KrsticPredictor::plausible(const JointState& rho) const {
  // Far outside the joint box or faster than any joint moves: the model has blown up.
  constexpr double kMarginRad = 3.14159, kMaxSpeedRadS = 100;
  const auto& lim = model_.limits();
  return rho.q.allFinite() && rho.dq.allFinite() && (rho.q.array() > lim.q_min.array() - kMarginRad).all() &&
         (rho.q.array() < lim.q_max.array() + kMarginRad).all() && rho.dq.cwiseAbs().maxCoeff() < kMaxSpeedRadS;
}

void KrsticPredictor::recover(const JointState& x_now, int window) {
  // Rebuild from the newest measurement with the nominal model (the adaptation may be what failed),
  // at most once per window (O(window) each): in between the measured state stands in.
  if (!in_recovery_) ++recoveries_;  // one event per episode of failed predictions
  in_recovery_ = true;
  reset_adaptation();
  job_active_ = false;
  JointState rho = x_now;
  if (k_ - last_recovery_rebuild_ < std::max(window, 1)) {
    // rebuilt less than a window ago: the measurement this tick
  } else if (mode_ == PredictorMode::incremental_rectangle || mode_ == PredictorMode::incremental_trapezoid) {
    last_recovery_rebuild_ = k_;
    rho = rebuild(x_now, window);
    has_pending_ = false;
  } else {
    last_recovery_rebuild_ = k_;
    for (int64_t i = k_ - window; i < k_; ++i) rho = rk4(rho, input(i));
  }
  if (!plausible(rho)) rho = x_now;  // still not: act on the measurement
  rho_ = rho;
  chain_ = rho;
}

void KrsticPredictor::hold_input(int ticks) {
  if (ticks <= 0) return;
  if (awaiting_commit_) commit_input(last_u_);
  for (int t = 0; t < ticks; ++t) {
    inputs_[slot(k_)] = last_u_;
    if (mode_ == PredictorMode::forward_amortized) chain_ = rk4(chain_, last_u_);
    ++k_;
  }
  held_ += ticks;
  if (mode_ == PredictorMode::incremental_rectangle || mode_ == PredictorMode::incremental_trapezoid) {
    need_rebuild_ = true;  // the stored rho_i have no terms for the held ticks
    has_pending_ = false;
  }
}

void KrsticPredictor::set_horizon(double horizon_s) {
  if (!(horizon_s >= 0.0) || horizon_s > max_samples_ * ts_ + 0.5 * ts_) {
    throw std::invalid_argument("KrsticPredictor::set_horizon: horizon_s must be in [0, " +
                                std::to_string(max_samples_ * ts_) + "] s");
  }
  const int n = samples(horizon_s, ts_);
  horizon_s_ = horizon_s;
  if (n != n_) {
    n_ = n;
    // The stored rho_i predicted x(t_i + h_old): rebuild for the new h (forward_amortized may
    // instead let its next background integration take the new window).
    if (mode_ != PredictorMode::forward_amortized || rebuild_on_horizon_change_) need_rebuild_ = true;
  }
}

JointState KrsticPredictor::flow(const JointState& x, const JointVector& u) const {
  if (adaptation_ != PredictorAdaptation::none) return {x.dq, corrected_dynamics(model_, corr_, x.q, x.dq, u)};
  return {x.dq, model_.forward_dynamics(x.q, x.dq, u - friction_.torque(x.dq))};
}

JointState KrsticPredictor::rk4(const JointState& x, const JointVector& u) const {
  if (adaptation_ != PredictorAdaptation::none) return corrected_rk4(model_, corr_, x, u, ts_);
  return robots::rk4_step(x, ts_, [this, &u](const JointVector& q, const JointVector& dq) {
    return model_.forward_dynamics(q, dq, u - friction_.torque(dq));
  });
}

const JointVector& KrsticPredictor::input(int64_t i) const {
  if (i < 0) return u_hold_;  // before the first tick: what the delay line held (eq. 3.3)
  return inputs_[slot(i)];
}

void KrsticPredictor::push_term(int64_t i, const JointState& t) {
  terms_[slot(i)] = t;
  if (hi_ < lo_) lo_ = i;  // empty window: it starts here
  hi_ = i;
  add_to(sum_, t);
  if (drift_guard_) add_to(shadow_, t);
}

void KrsticPredictor::move_window_start(int64_t new_lo) {
  while (lo_ < new_lo) {
    if (lo_ <= hi_) sub_from(sum_, term(lo_));
    ++lo_;
  }
  while (lo_ > new_lo) {  // the age grew: take older (still valid) terms back in
    --lo_;
    if (lo_ <= hi_) add_to(sum_, term(lo_));
  }
}

void KrsticPredictor::guard_check() {
  if (!drift_guard_) return;
  if (lo_ == checkpoint_ && hi_ >= checkpoint_) {
    // The window is exactly the terms pushed since the checkpoint: their plain sum (additions
    // only, at most one window long) replaces the add/subtract running sum.
    sum_ = shadow_;
    ++resyncs_;
    checkpoint_ = hi_ + 1;
    shadow_.q.setZero();
    shadow_.dq.setZero();
  } else if (lo_ > checkpoint_) {
    // The window start jumped over the checkpoint (age shrank by several samples): restart.
    checkpoint_ = hi_ + 1;
    shadow_.q.setZero();
    shadow_.dq.setZero();
  }
}

JointState KrsticPredictor::rebuild(const JointState& x_now, int window) {
  // Eq. 3.3 / horizon change: rho over the window by forward integration of the model from x_now
  // with the stored inputs, then every term and the sum recomputed exactly. O(window), once.
  ++rebuilds_;
  const int dof = model_.dof();
  sum_ = zero_state(dof);
  shadow_ = zero_state(dof);
  const int64_t first = k_ - window;
  lo_ = first;
  hi_ = first - 1;
  checkpoint_ = first;
  valid_lo_ = first;
  JointState rho = x_now;
  for (int64_t i = first; i < k_; ++i) {
    const JointVector& u = input(i);
    const JointState next = rk4(rho, u);
    if (mode_ == PredictorMode::incremental_rectangle) {
      push_term(i, plus(zero_state(dof), flow(rho, u), ts_));
    } else if (mode_ == PredictorMode::incremental_trapezoid) {
      push_term(i, scaled_sum(0.5 * ts_, flow(rho, u), flow(next, u)));
    }
    rho = next;
  }
  if (drift_guard_) {  // the sum is exact now: start the next checkpoint after it
    checkpoint_ = hi_ + 1;
    shadow_ = zero_state(dof);
  }
  need_rebuild_ = false;
  return rho;
}

JointState KrsticPredictor::predict(const JointState& x_now, double age_s) {
  if (x_now.q.size() != model_.dof() || x_now.dq.size() != model_.dof()) {
    throw std::invalid_argument("KrsticPredictor::predict: x_now must have sizes " + std::to_string(model_.dof()));
  }
  if (awaiting_commit_) commit_input(last_u_);  // missed commit: the plant holds the last input
  const int age_n = age_s > 0.0 ? samples(age_s, ts_) : 0;
  int window = n_ + age_n;
  if (window > max_samples_) {
    window = max_samples_;
    ++clamped_;
  }
  last_window_ = window;
  const int64_t first = k_ - window;  // u_first .. u_{k-1} act on the plant over the horizon
  if (adaptation_ != PredictorAdaptation::none) observe(x_now, first);

  if (mode_ == PredictorMode::forward_integration) {
    JointState rho = x_now;
    for (int64_t i = first; i < k_; ++i) rho = rk4(rho, input(i));
    rho_ = rho;
  } else if (mode_ == PredictorMode::forward_amortized) {
    if (need_rebuild_) {
      // Start and horizon change: one full integration now (O(window), once).
      ++rebuilds_;
      JointState rho = x_now;
      for (int64_t i = first; i < k_; ++i) rho = rk4(rho, input(i));
      chain_ = rho;
      job_active_ = false;
      need_rebuild_ = false;
    } else {
      if (!job_active_) {  // anchor a new background integration on this measurement
        job_state_ = x_now;
        job_next_ = first;
        job_active_ = true;
      }
      for (int s = 0; s < steps_per_tick_ && job_next_ < k_; ++s) {
        job_state_ = rk4(job_state_, input(job_next_));
        ++job_next_;
      }
      if (job_next_ == k_) {  // caught up: the measurement-anchored prediction replaces the chain
        chain_ = job_state_;
        job_active_ = false;
        ++reanchors_;
      }
    }
    rho_ = chain_;
  } else if (need_rebuild_ || first < valid_lo_) {
    rho_ = rebuild(x_now, window);
  } else if (mode_ == PredictorMode::incremental_rectangle) {
    // eq. 3.17: rho_k = x_k + Ts sum_{i=k-n}^{k-1} f(rho_i, u_i); terms up to k-1 are complete.
    move_window_start(first);
    guard_check();
    rho_ = plus(x_now, sum_);
  } else {
    // Trapezoid: complete interval terms k-n .. k-2 are in the window; the newest interval k-1
    // needs rho_k itself, so it is closed by one Heun step from rho_{k-1}.
    move_window_start(first);
    guard_check();
    const JointState base = plus(x_now, sum_);
    if (window == 0 || !has_pending_) {
      rho_ = x_now;
    } else {
      const JointVector& u = input(k_ - 1);
      const JointState euler = plus(base, pending_f_, ts_);
      rho_ = plus(base, plus(pending_f_, flow(euler, u)), 0.5 * ts_);
    }
    if (has_pending_) push_term(k_ - 1, scaled_sum(0.5 * ts_, pending_f_, flow(rho_, input(k_ - 1))));
    if (window == 0) move_window_start(k_);  // nothing of the past is in a zero horizon
  }
  if (!plausible(rho_)) {
    recover(x_now, window);
  } else {
    in_recovery_ = false;
  }
  awaiting_commit_ = true;
  return rho_;
}

void KrsticPredictor::commit_input(const JointVector& u) {
  if (!awaiting_commit_) throw std::logic_error("KrsticPredictor::commit_input without predict()");
  if (u.size() != model_.dof()) {
    throw std::invalid_argument("KrsticPredictor::commit_input: u must have size " + std::to_string(model_.dof()));
  }
  inputs_[slot(k_)] = u;
  last_u_ = u;
  if (mode_ == PredictorMode::forward_amortized) {
    chain_ = rk4(rho_, u);  // open loop until the next re-anchoring
  } else if (mode_ == PredictorMode::incremental_rectangle) {
    const JointState f = flow(rho_, u);
    push_term(k_, {ts_ * f.q, ts_ * f.dq});
  } else if (mode_ == PredictorMode::incremental_trapezoid) {
    pending_f_ = flow(rho_, u);
    has_pending_ = true;
  }
  ++k_;
  awaiting_commit_ = false;
}

JointState KrsticPredictor::window_sum_exact() const {
  JointState s = zero_state(model_.dof());
  for (int64_t i = lo_; i <= hi_; ++i) add_to(s, term(i));
  return s;
}

}  // namespace teleop::control
