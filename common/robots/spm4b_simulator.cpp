// Spm4bSimulator: Runge-Kutta-Nystrom (robots/spm4b.hpp) on the motor angles with the passive angles projected by
// Newton at every stage (robots/spm4b.hpp); the kinematics, the leg elimination and ReducedDynamics are in spm4b.cpp.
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

PassiveSolution Spm4bSimulator::solve_near(const Posture& from, const Active& theta, Legs& l, bool exact_trig) const {
  // Guess: the nearby posture's x moved along dx = G dtheta (first-order predictor), so Newton starts
  // within O(dtheta^2) of the branch it continues; its sin/cos turned from that posture's.
  const Active dtheta = theta - from.theta;
  const Passive dx = from.terms.sensitivity() * dtheta;
  const detail::LegElimination* chord = &from.terms.passive_factor();
  if (exact_trig) return detail::solve_passive(p_, azimuths_, from.x + dx, detail::trig_at(theta, from.x + dx), l, chord);
  return detail::solve_passive(p_, azimuths_, from.x + dx, detail::turned(from.terms.legs().trig, dtheta, dx), l, chord);
}

bool Spm4bSimulator::solve_stage(const Posture& from, const Active& theta, Passive& stage_x) const {
  const PassiveSolution s = solve_near(from, theta, stage_.legs_);
  if (!s.converged) return false;
  stage_x = s.x;
  stage_.evaluate();  // the legs of the converged iterate are those of the solution: not evaluated again
  return true;
}

StepStatus Spm4bSimulator::step(const Active& tau, double dt) {
  if (status_ != StepStatus::kOk) return status_;
  if (!(dt > 0.0) || !tau.allFinite()) return StepStatus::kInvalidInput;
  const double h = dt, h2 = dt * dt;
  const Posture current{theta_, x_, posture()};

  // Runge-Kutta-Nystrom (the class comment): ddtheta at the stages.
  const Active k1 = posture().acceleration(dtheta_, tau);  // stage 1: the last projection's terms
  if (!k1.allFinite()) return status_ = StepStatus::kLossOfAssembly;
  Active theta_mid = theta_ + 0.5 * h * dtheta_ + (h2 / 8.0) * k1;
  const bool two_step = last_mid_.valid;
  // The shared posture's h^3 term, theta''' h^3 / 48, from the last step's stage 3 under this step's
  // torque (M^-1 and n there are kept; f is affine in tau): with it the new posture can be stage 4.
  if (two_step) theta_mid += (h2 * h / 48.0) * ((k1 - last_mid_.M_inv * (tau - last_mid_.n)) / last_mid_.lead);
  Passive x_mid;
  if (!solve_stage(current, theta_mid, x_mid)) return status_ = StepStatus::kLossOfAssembly;
  const Active k2 = stage_.acceleration(dtheta_ + 0.5 * h * k1, tau);  // stages 2 and 3: one posture
  const Active n3 = stage_.velocity_product(dtheta_ + 0.5 * h * k2);
  const Active k3 = stage_.mass_matrix_inverse() * (tau - n3);
  if (!k2.allFinite() || !k3.allFinite()) return status_ = StepStatus::kLossOfAssembly;
  const LastMidStage mid{stage_.mass_matrix_inverse(), n3, 0.5 * h, true};
  const Active theta_new = theta_ + h * dtheta_ + (h2 / 6.0) * (k1 + k2 + k3);

  // The new posture (the position-level projection: x re-solved at the new theta). Its sin/cos are
  // turned from the stage it starts from, and computed afresh every kExactTrigPeriod steps: turning
  // from posture to posture alone would let their round-off drift over a run.
  ReducedDynamics& next = posture_[1 - current_];
  const bool exact_trig = ++steps_since_exact_trig_ >= kExactTrigPeriod;
  if (exact_trig) steps_since_exact_trig_ = 0;
  Active k4;
  PassiveSolution s;
  if (two_step) {
    // Stage 4 at the new posture, guessed from the shared one (h/2 away).
    s = solve_near({theta_mid, x_mid, stage_}, theta_new, next.legs_, exact_trig);
    if (!s.converged) return status_ = StepStatus::kLossOfAssembly;
    next.evaluate();
    k4 = next.acceleration(dtheta_ + h * k3, tau);
  } else {
    // The first step, with no last stage 3: Nystrom's own stage 4 posture, and the new one from it.
    const Active theta_4 = theta_ + h * dtheta_ + 0.5 * h2 * k3;
    Passive x_4;
    if (!solve_stage(current, theta_4, x_4)) return status_ = StepStatus::kLossOfAssembly;
    k4 = stage_.acceleration(dtheta_ + h * k3, tau);
    s = solve_near({theta_4, x_4, stage_}, theta_new, next.legs_, exact_trig);
    if (!s.converged) return status_ = StepStatus::kLossOfAssembly;
    next.evaluate();
  }
  if (!k4.allFinite()) return status_ = StepStatus::kLossOfAssembly;

  last_mid_ = mid;
  theta_ = theta_new;
  dtheta_ += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x_ = s.x;
  residual_ = s.residual;
  time_ += dt;
  current_ = 1 - current_;
  const double sign = measure_posture();
  // A sign change of det A means a step jumped over the singularity between two samples.
  if (is_singular() || sign != det_sign_) status_ = StepStatus::kTypeIISingularity;
  return status_;
}

}  // namespace teleop::robots::spm4b
