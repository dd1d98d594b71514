#include "control/step_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "control/model_linearization.hpp"
#include "control/detail/fail.hpp"

namespace teleop::control {

namespace {

using detail::fail;

}  // namespace

StepMetrics step_metrics(const std::vector<double>& t, const std::vector<VectorXd>& q, const VectorXd& q0,
                         const VectorXd& q_target, double band) {
  if (!(band > 0.0 && band < 1.0)) fail("step_metrics: band must be in (0, 1), got " + std::to_string(band));
  if (t.size() < 2) fail("step_metrics: needs at least 2 samples, got " + std::to_string(t.size()));
  if (q.size() != t.size())
    fail("step_metrics: " + std::to_string(t.size()) + " times but " + std::to_string(q.size()) + " samples");
  const Eigen::Index n = q0.size();
  if (q_target.size() != n)
    fail("step_metrics: q0 has " + std::to_string(n) + " joints, q_target " + std::to_string(q_target.size()));
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (q[k].size() != n) fail("step_metrics: sample " + std::to_string(k) + " has the wrong size");
    if (k > 0 && !(t[k] > t[k - 1])) fail("step_metrics: times must increase (sample " + std::to_string(k) + ")");
  }

  StepMetrics m;
  const auto nj = static_cast<std::size_t>(n);
  m.settling_time_s.assign(nj, 0.0);
  m.overshoot.assign(nj, 0.0);
  m.steady_state_error_rad.assign(nj, 0.0);
  bool finite = true;
  for (const auto& s : q) finite = finite && s.allFinite();

  int unsettled = -1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const double size = q_target(i) - q0(i);
    m.steady_state_error_rad[ii] = std::abs(q.back()(i) - q_target(i));
    if (size == 0.0) continue;
    const double bound = band * std::abs(size);
    double peak = 0.0;
    std::size_t last_out = t.size();  // index of the last sample outside the band
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double e = q[k](i) - q_target(i);
      peak = std::max(peak, e / size);
      if (!(std::abs(e) <= bound)) last_out = k;  // NaN counts as outside
    }
    m.overshoot[ii] = peak;
    if (last_out == t.size()) {
      m.settling_time_s[ii] = 0.0;
    } else if (last_out + 1 == t.size()) {
      m.settling_time_s[ii] = std::numeric_limits<double>::infinity();
      if (unsettled < 0) unsettled = static_cast<int>(i);
    } else {
      const double e0 = q[last_out](i) - q_target(i), e1 = q[last_out + 1](i) - q_target(i);
      const double edge = e0 > 0.0 ? bound : -bound;
      const double frac = std::isfinite(e0) ? std::clamp((e0 - edge) / (e0 - e1), 0.0, 1.0) : 1.0;
      m.settling_time_s[ii] = t[last_out] + frac * (t[last_out + 1] - t[last_out]) - t.front();
    }
  }
  m.stable = finite && unsettled < 0;
  if (!finite)
    m.outcome = "non-finite response";
  else if (unsettled >= 0)
    m.outcome = "not settled (joint " + std::to_string(unsettled + 1) + " outside the band at the end)";
  else
    m.outcome = "settled";
  return m;
}

StepMetrics linear_step_response(const StateFeedbackDesign& design, double Ts, const VectorXd& q_start,
                                 const VectorXd& q_target, double duration_s, double band) {
  const Eigen::Index n = design.K.rows();
  if (q_start.size() != n || q_target.size() != n || design.plant.A.rows() != 2 * n || design.plant.B.cols() != n)
    fail("linear_step_response: sizes of the design and of the step disagree");
  if (!(Ts > 0.0) || !(duration_s > 0.0)) fail("linear_step_response: Ts and duration_s must be > 0");
  const VectorXd q0 = design.q0.size() == n ? design.q0 : VectorXd::Zero(n);
  const VectorXd tau0 = design.tau0.size() == n ? design.tau0 : VectorXd::Zero(n);
  DiscreteStateFeedback ctl(feedback_config(design, Ts));
  const LinearModel zoh = discretize_zoh(design.plant.A, design.plant.B, Ts);
  VectorXd x = VectorXd::Zero(2 * n);  // [q - q0; dq]
  x.head(n) = q_start - q0;
  const auto steps = static_cast<std::size_t>(std::llround(duration_s / Ts));
  std::vector<double> t{0.0};
  std::vector<VectorXd> q{q_start};
  t.reserve(steps + 1);
  q.reserve(steps + 1);
  const JointVector ref = q_target;
  for (std::size_t k = 0; k < steps; ++k) {
    const JointVector tau = ctl.update(JointVector(q0 + x.head(n)), JointVector(x.tail(n)), ref);
    x = zoh.A * x + zoh.B * (VectorXd(tau) - tau0);
    t.push_back(static_cast<double>(k + 1) * Ts);
    q.emplace_back(q0 + x.head(n));
  }
  return step_metrics(t, q, q_start, q_target, band);
}

Spm4bStepResult run_spm4b_step(const Spm4bDesign& design, const Eigen::Vector3d& step, double duration_s,
                               double Ts) {
  namespace spm = robots::spm4b;
  if (!(duration_s > 0.0)) fail("run_spm4b_step: duration_s must be > 0, got " + std::to_string(duration_s));
  if (!(Ts > 0.0)) fail("run_spm4b_step: Ts must be > 0, got " + std::to_string(Ts));
  if (!step.allFinite()) fail("run_spm4b_step: the step must be finite");

  Spm4bStepResult r;
  r.design = design;
  r.step = step;
  std::vector<double> tau0;
  const LinearModel lin = linearize_named("spm4b", {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, tau0);
  StateFeedbackDesignSpec spec;
  spec.poles = design;
  const StateFeedbackDesign d = design_state_feedback(lin, spec, Ts);
  r.block_poles = d.block_poles;
  r.K = d.K;
  r.predicted_settling_time_s = *d.predicted_settling_time_s;
  r.predicted_overshoot = *d.predicted_overshoot;

  const DiscreteStateFeedbackConfig cfg = feedback_config(d, Ts);
  const auto steps = static_cast<std::size_t>(std::llround(duration_s / Ts));
  const JointVector ref = step;

  // Linear prediction: the same discrete controller on the ZOH plant.
  r.linear = linear_step_response(d, Ts, VectorXd::Zero(3), step, duration_s, design.band);

  // Nonlinear experiment.
  DiscreteStateFeedback ctl(cfg);
  spm::Spm4bSimulator sim;
  r.t.reserve(steps + 1);
  r.theta.reserve(steps + 1);
  r.tau.reserve(steps);
  r.inverse_condition.reserve(steps + 1);
  r.t.push_back(0.0);
  r.theta.emplace_back(sim.theta());
  r.inverse_condition.push_back(sim.inverse_condition());
  r.min_inverse_condition = sim.inverse_condition();
  for (std::size_t k = 0; k < steps; ++k) {
    const JointVector tau = ctl.update(JointVector(sim.theta()), JointVector(sim.dtheta()), ref);
    const spm::StepStatus st = sim.step(spm::Active(tau), Ts);
    r.status = st;
    if (st == spm::StepStatus::kLossOfAssembly || st == spm::StepStatus::kInvalidInput) {
      // The state is unchanged: the step that failed would have ended at (k + 1) Ts.
      r.stop_time_s = static_cast<double>(k + 1) * Ts;
      break;
    }
    r.tau.emplace_back(tau);
    r.t.push_back(static_cast<double>(k + 1) * Ts);
    r.theta.emplace_back(sim.theta());
    r.inverse_condition.push_back(sim.inverse_condition());
    r.min_inverse_condition = std::min(r.min_inverse_condition, sim.inverse_condition());
    if (st == spm::StepStatus::kTypeIISingularity) {  // the state reached the singular sample: keep it, stop
      r.stop_time_s = r.t.back();
      break;
    }
  }
  r.metrics = step_metrics(r.t, r.theta, VectorXd::Zero(3), step, design.band);
  if (r.status != spm::StepStatus::kOk) {
    r.metrics.stable = false;
    const char* what = r.status == spm::StepStatus::kTypeIISingularity ? "singularity"
                       : r.status == spm::StepStatus::kLossOfAssembly  ? "loss of assembly"
                                                                       : "invalid torque";
    char at[32];
    std::snprintf(at, sizeof at, "%.3f", r.stop_time_s);
    r.metrics.outcome = std::string(what) + " at t = " + at + " s";
  }
  return r;
}

}  // namespace teleop::control
