#include "control/plant_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::control {
namespace {

bool finite(const robots::JointState& x) { return x.q.allFinite() && x.dq.allFinite(); }

JointVector or_zero(const JointVector& v, int dof) { return v.size() == dof ? v : JointVector::Zero(dof); }

JointVector tanh_of(const JointVector& dq, double vs) { return (dq.array() / vs).tanh().matrix(); }

}  // namespace

JointVector corrected_dynamics(const robots::RobotModel& model, const ModelCorrection& c, const JointVector& q,
                               const JointVector& dq, const JointVector& u) {
  JointVector tau = u - c.friction.torque(dq);
  if (c.disturbance.size() == tau.size()) tau += c.disturbance;
  if (c.mass_scale != 1.0) tau /= c.mass_scale;
  return model.forward_dynamics(q, dq, tau);
}

robots::JointState corrected_rk4(const robots::RobotModel& model, const ModelCorrection& c,
                                 const robots::JointState& x, const JointVector& u, double dt_s) {
  return robots::rk4_step(x, dt_s, [&](const JointVector& q, const JointVector& dq) {
    return corrected_dynamics(model, c, q, dq, u);
  });
}

DisturbanceObserver::DisturbanceObserver(int dof, double sample_time_s, double time_constant_s,
                                         const JointVector& max_torque)
    : ts_(sample_time_s), gain_(0), d_(JointVector::Zero(dof)), max_(or_zero(max_torque, dof)) {
  if (!(sample_time_s > 0) || !(time_constant_s > 0))
    throw std::invalid_argument("DisturbanceObserver: sample time and time constant must be > 0 s");
  gain_ = std::min(1.0, sample_time_s / time_constant_s);
}

void DisturbanceObserver::update(const robots::RobotModel& model, ModelCorrection& c,
                                 const robots::JointState& x_prev, const robots::JointState& x_now,
                                 const JointVector& u) {
  if (!finite(x_prev) || !finite(x_now) || !u.allFinite()) return;
  c.disturbance = d_;
  const robots::JointState predicted = corrected_rk4(model, c, x_prev, u, ts_);
  // The torque that would have produced the velocity actually reached, minus the one assumed.
  const JointVector step = gain_ * (model.mass_matrix(x_prev.q) * (x_now.dq - predicted.dq)) / ts_;
  if (!step.allFinite()) return;
  d_ = (d_ + step).cwiseMax(-max_).cwiseMin(max_);
  c.disturbance = d_;
}

ParameterIdentifier::ParameterIdentifier(int dof, const Settings& settings, const robots::JointFriction& prior)
    : dof_(dof), s_(settings) {
  if (!(s_.sample_time_s > 0) || !(s_.filter_bandwidth_rad_s > 0) || !(s_.forgetting_time_s > 0) ||
      !(s_.coulomb_smoothing_velocity > 0) || !(s_.torque_noise_n_m > 0) || !(s_.gate > 0))
    throw std::invalid_argument("ParameterIdentifier: sample time, filter bandwidth, forgetting time and "
                                "smoothing velocity must be > 0");
  const int m = 1 + 2 * dof;
  theta0_ = Vector::Zero(m);
  theta0_(0) = 1.0;
  theta0_.segment(1, dof) = or_zero(prior.viscous, dof);
  theta0_.segment(1 + dof, dof) = or_zero(prior.coulomb, dof);
  // Prior standard deviations: 30 % on the mass scale; friction of the order of the Omni's nominal
  // values (docs/models.md §3), or of the prior itself if larger.
  sigma0_ = Vector::Zero(m);
  sigma0_(0) = 0.3;
  for (int j = 0; j < dof; ++j) {
    sigma0_(1 + j) = std::max(2e-3, 2 * theta0_(1 + j));
    sigma0_(1 + dof + j) = std::max(1e-2, 2 * theta0_(1 + dof + j));
  }
  mu_ = 1.0 - s_.sample_time_s / s_.forgetting_time_s;
  r2_ = s_.torque_noise_n_m * s_.torque_noise_n_m;
  reset();
}

void ParameterIdentifier::reset() {
  theta_ = theta0_;
  p_ = sigma0_.array().square().matrix().asDiagonal();
  trace0_ = p_.trace();
  primed_ = false;
  updates_ = rejected_ = 0;
}

void ParameterIdentifier::write(ModelCorrection& c) const {
  c.mass_scale = theta_(0);
  c.friction.viscous = theta_.segment(1, dof_);
  c.friction.coulomb = theta_.segment(1 + dof_, dof_);
  c.friction.coulomb_smoothing_velocity = s_.coulomb_smoothing_velocity;
}

void ParameterIdentifier::update(const robots::RobotModel& model, ModelCorrection& c,
                                 const robots::JointState& x_prev, const robots::JointState& x_now,
                                 const JointVector& u) {
  if (!finite(x_prev) || !finite(x_now) || !u.allFinite()) return;
  // The interval's momentum balance (trapezoid, O(Ts^2)): u = s (dp0 / Ts + beta) + b dq + c tanh,
  // beta = G0 - C0^T dq; no acceleration, and the filter below smooths the momentum difference.
  auto beta = [&](const robots::JointState& x) {
    return JointVector(model.gravity(x.q) - model.coriolis_matrix(x.q, x.dq).transpose() * x.dq);
  };
  const double vs = s_.coulomb_smoothing_velocity;
  const JointVector r = (model.mass_matrix(x_now.q) * x_now.dq - model.mass_matrix(x_prev.q) * x_prev.dq) /
                            s_.sample_time_s + 0.5 * (beta(x_prev) + beta(x_now));
  const JointVector v = 0.5 * (x_prev.dq + x_now.dq);
  const JointVector t = 0.5 * (tanh_of(x_prev.dq, vs) + tanh_of(x_now.dq, vs));
  if (!r.allFinite()) return;
  if (!primed_) {  // filters start at the first interval: the filtered balance holds from the start
    rf_ = r;
    vf_ = v;
    tf_ = t;
    uf_ = u;
    primed_ = true;
  } else {
    const double a = std::min(1.0, s_.filter_bandwidth_rad_s * s_.sample_time_s);
    rf_ += a * (r - rf_);
    vf_ += a * (v - vf_);
    tf_ += a * (t - tf_);
    uf_ += a * (u - uf_);
  }
  const int m = 1 + 2 * dof_;
  const Vector theta_before = theta_;
  const Matrix p_before = p_;
  for (int j = 0; j < dof_; ++j) {  // one RLS row per joint
    Vector phi = Vector::Zero(m);
    phi(0) = rf_(j);
    phi(1 + j) = vf_(j);
    phi(1 + dof_ + j) = tf_(j);
    const Vector pphi = p_ * phi;
    const double s = r2_ + phi.dot(pphi);  // the innovation's expected variance
    const double e = uf_(j) - phi.dot(theta_);
    if (e * e > s_.gate * s_.gate * s) {  // an interval the model cannot explain (end stop, wrong input)
      ++rejected_;
      continue;
    }
    const Vector k = pphi / s;
    theta_ += k * e;
    p_ -= k * pphi.transpose();
  }
  // Forget only while the covariance is below its prior (no wind-up in a poorly excited stretch).
  if (p_.trace() < trace0_) p_ /= mu_;
  theta_(0) = std::clamp(theta_(0), s_.mass_scale_min, s_.mass_scale_max);
  // Friction within [0, prior + 5 prior standard deviations]: far beyond any real joint's.
  theta_.tail(2 * dof_) =
      theta_.tail(2 * dof_).cwiseMax(0.0).cwiseMin(theta0_.tail(2 * dof_) + 5 * sigma0_.tail(2 * dof_));
  if (!theta_.allFinite() || !p_.allFinite()) {
    theta_ = theta_before;
    p_ = p_before;
  } else {
    ++updates_;
  }
  write(c);
}

}  // namespace teleop::control
