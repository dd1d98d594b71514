// Spm4bSimulator: RK4 on the motor angles with the passive angles projected by Newton at every
// stage (robots/spm4b.hpp); the kinematics, the leg elimination and ReducedDynamics are in spm4b.cpp.
#include <stdexcept>

#include "robots/spm4b.hpp"

namespace teleop::robots::spm4b {

using detail::Legs;

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& theta, const Active& dtheta,
                               const Passive& guess)
    : p_(p), azimuths_(detail::leg_azimuths(p)), theta_(theta), dtheta_(dtheta) {
  const PassiveSolution s = detail::solve_passive(p_, azimuths_, theta_, guess, posture_[current_].legs_);
  if (!s.converged) throw std::invalid_argument("Spm4bSimulator: start posture does not assemble");
  x_ = s.x;
  residual_ = s.residual;
  posture_[current_].evaluate();
  det_sign_ = measure_posture();
  if (inverse_condition() < p_.singularity_threshold)
    throw std::invalid_argument("Spm4bSimulator: start posture is Type-II singular");
}

double Spm4bSimulator::measure_posture() {
  inv_cond_bound_ = posture().inverse_condition_bound();
  inv_cond_ = kNotComputed;
  return posture().passive_factor().determinant() > 0.0 ? 1.0 : -1.0;
}

bool Spm4bSimulator::bound_near_threshold() const {
  // bound <= sigma_min / sigma_max: where the bound clears the threshold (with a margin far above
  // the round-off of either figure) the exact ratio does too, and the SVD is not needed.
  constexpr double kRoundOffMargin = 1.001;
  return inv_cond_bound_ < kRoundOffMargin * p_.singularity_threshold;
}

bool Spm4bSimulator::is_singular() const {
  return bound_near_threshold() && inverse_condition() < p_.singularity_threshold;
}

double Spm4bSimulator::singularity_measure() const {
  return bound_near_threshold() ? inverse_condition() : inv_cond_bound_;
}

double Spm4bSimulator::inverse_condition() const {
  if (inv_cond_ == kNotComputed) inv_cond_ = detail::singular_value_ratio(posture().passive_jacobian());
  return inv_cond_;
}

Spm4bSimulator::Spm4bSimulator(const Parameters& p, const Active& dtheta)
    : Spm4bSimulator(p, Active::Zero(), dtheta, reference_passive(p)) {}

Angles Spm4bSimulator::dq() const { return join(dtheta_, posture().sensitivity() * dtheta_); }

double Spm4bSimulator::kinetic_energy() const { return spm4b::kinetic_energy(p_, q(), dq()); }

PassiveSolution Spm4bSimulator::solve_near(const Active& theta, Legs& l, bool exact_trig) const {
  // Guess: the current x moved along dx = G dtheta (first-order predictor), so Newton starts
  // within O(dt^2) of the branch it continues; its sin/cos turned from the current posture's.
  const Active dtheta = theta - theta_;
  const Passive dx = posture().sensitivity() * dtheta;
  if (exact_trig) {
    const detail::Trig trig = detail::trig_at(theta, x_ + dx);
    return detail::solve_passive(p_, azimuths_, x_ + dx, trig, l, &posture().passive_factor());
  }
  return detail::solve_passive(p_, azimuths_, x_ + dx, detail::turned(posture().legs().trig, dtheta, dx), l,
                               &posture().passive_factor());
}

bool Spm4bSimulator::derivative(const Active& theta, const Active& dtheta, const Active& tau, Active& dd) const {
  if (!solve_near(theta, stage_.legs_).converged) return false;
  // The legs of the converged iterate are those of the solution: not evaluated again.
  stage_.evaluate();
  dd = stage_.acceleration(dtheta, tau);
  return dd.allFinite();
}

StepStatus Spm4bSimulator::step(const Active& tau, double dt) {
  if (status_ != StepStatus::kOk) return status_;
  if (!(dt > 0.0) || !tau.allFinite()) return StepStatus::kInvalidInput;

  Active k1v, k2v, k3v, k4v;  // ddtheta at the stages
  const Active k1x = dtheta_;
  // Stage 1 is at the current posture, whose terms the last projection left in posture_.
  k1v = posture().acceleration(k1x, tau);
  bool ok = k1v.allFinite();
  const Active th2 = theta_ + 0.5 * dt * k1x, k2x = dtheta_ + 0.5 * dt * k1v;
  if (ok) ok = derivative(th2, k2x, tau, k2v);
  const Active th3 = theta_ + 0.5 * dt * k2x, k3x = dtheta_ + 0.5 * dt * k2v;
  if (ok) ok = derivative(th3, k3x, tau, k3v);
  const Active th4 = theta_ + dt * k3x, k4x = dtheta_ + dt * k3v;
  if (ok) ok = derivative(th4, k4x, tau, k4v);
  if (!ok) return status_ = StepStatus::kLossOfAssembly;

  const Active theta_new = theta_ + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
  const Active dtheta_new = dtheta_ + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  // Position-level projection: x re-solved from the previous solution at the new theta.
  ReducedDynamics& next = posture_[1 - current_];
  // Its guess's sin/cos are computed, not turned: turning from posture to posture would let their
  // round-off drift over a run; the stages turn from this one and start afresh every step.
  const PassiveSolution s = solve_near(theta_new, next.legs_, /*exact_trig=*/true);
  if (!s.converged) return status_ = StepStatus::kLossOfAssembly;

  theta_ = theta_new;
  dtheta_ = dtheta_new;
  x_ = s.x;
  residual_ = s.residual;
  time_ += dt;
  next.evaluate();  // G (next step's predictor), A and its LU, and the next step's stage 1
  current_ = 1 - current_;
  const double sign = measure_posture();
  // A sign change of det A means a step jumped over the singularity between two samples.
  if (is_singular() || sign != det_sign_) status_ = StepStatus::kTypeIISingularity;
  return status_;
}

}  // namespace teleop::robots::spm4b
