#include "robots/spm4b_model.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include "robots/model_registry.hpp"

namespace teleop::robots::spm4b {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBoxRad = 1.0;
constexpr double kTorqueGuardNm = 10.0;

Active active_of(const JointVector& q) { return Active(q(0), q(1), q(2)); }

}  // namespace

PassiveSolution continue_passive(const Parameters& p, const Active& theta_from, const Passive& x_from,
                                 const Active& theta) {
  const Active delta = theta - theta_from;
  const int steps = std::max(1, static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / kContinuationStep)));
  PassiveSolution s;
  s.x = x_from;
  Active at = theta_from;
  for (int k = 1; k <= steps; ++k) {
    const Active next = theta_from + (static_cast<double>(k) / steps) * delta;
    // First-order predictor along dx = G dtheta keeps Newton within O(step^2) of the branch.
    const Passive guess = s.x + sensitivity(p, join(at, s.x)) * (next - at);
    s = solve_passive(p, next, guess);
    if (!s.converged) return s;
    at = next;
  }
  return s;
}

Model::Model(const Parameters& p) : p_(p), cached_x_(reference_passive(p)) {
  limits_.q_min = JointVector::Constant(kActive, -kBoxRad);
  limits_.q_max = JointVector::Constant(kActive, kBoxRad);
  limits_.tau_max = JointVector::Constant(kActive, kTorqueGuardNm);
  // The reference posture must assemble exactly (Newton polishes the closed-form angles).
  cached_x_ = solve_passive(p_, Active::Zero(), cached_x_).x;
}

std::optional<Angles> Model::posture(const JointVector& theta_in) const {
  check_size(theta_in, "q");
  const Active theta = active_of(theta_in);
  if (!theta.allFinite()) return std::nullopt;
  PassiveSolution s;
  {
    const std::lock_guard<std::mutex> lock(cache_mutex_);
    // The same posture again (M, then C, in one control tick): already solved and checked.
    if (theta == cached_theta_) return join(theta, cached_x_);
    s = continue_passive(p_, cached_theta_, cached_x_, theta);
    if (!s.converged) return std::nullopt;
    const Angles q = join(theta, s.x);
    if (spm4b::inverse_condition(p_, q) < p_.singularity_threshold) return std::nullopt;
    cached_theta_ = theta;
    cached_x_ = s.x;
  }
  return join(theta, s.x);
}

namespace {
// Rows 9..17 of a point stack (or of J_P S) are C1, C2, C3.
template <typename Rows>
auto mean_of_C(const Rows& R) {
  return (R.template middleRows<3>(9) + R.template middleRows<3>(12) + R.template middleRows<3>(15)) / 3.0;
}
}  // namespace

Vector3 platform_centre(const Parameters& p, const Angles& q) { return mean_of_C(point_stack(p, q)); }

TaskJacobian platform_centre_jacobian(const Parameters& p, const Angles& q) {
  return platform_centre_jacobian(ReducedDynamics(p, q));
}

Vector3 platform_centre(const ReducedDynamics& posture) { return mean_of_C(posture.points()); }

TaskJacobian platform_centre_jacobian(const ReducedDynamics& posture) {
  return mean_of_C(posture.point_velocity_jacobian());
}

Vector3 Model::forward_kinematics(const JointVector& q) const {
  const auto full = posture(q);
  return full ? platform_centre(p_, *full) : Vector3::Constant(kNaN);
}

TaskJacobian Model::jacobian(const JointVector& q) const {
  const auto full = posture(q);
  return full ? platform_centre_jacobian(p_, *full) : TaskJacobian::Constant(3, kActive, kNaN);
}

std::optional<JointVector> Model::inverse_kinematics(const Vector3&) const { return std::nullopt; }

JointMatrix Model::mass_matrix(const JointVector& q) const {
  const auto full = posture(q);
  if (!full) return JointMatrix::Constant(kActive, kActive, kNaN);
  return reduced_mass_matrix(p_, *full);
}

JointMatrix Model::coriolis_matrix(const JointVector& q, const JointVector& dq) const {
  check_size(dq, "dq");
  const auto full = posture(q);
  if (!full) return JointMatrix::Constant(kActive, kActive, kNaN);
  const ReducedDynamics rd(p_, *full);
  const auto n = [&rd](const Active& v) { return rd.velocity_product(v); };
  // c[j][k] = (c_ijk)_i: symbols of the first kind, symmetric in (j, k), so six evaluations.
  std::array<std::array<Active, kActive>, kActive> c;
  for (int j = 0; j < kActive; ++j) c[j][j] = n(Active::Unit(j));
  for (int j = 0; j < kActive; ++j)
    for (int k = j + 1; k < kActive; ++k)
      c[j][k] = c[k][j] = 0.5 * (n(Active::Unit(j) + Active::Unit(k)) - c[j][j] - c[k][k]);
  JointMatrix C = JointMatrix::Zero(kActive, kActive);
  for (int j = 0; j < kActive; ++j)
    for (int k = 0; k < kActive; ++k) C.col(j) += c[j][k] * dq(k);  // C_ij = sum_k c_ijk dq_k
  return C;
}

JointVector Model::forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const {
  check_size(dq, "dq");
  check_size(tau, "tau");
  const auto full = posture(q);
  if (!full) return JointVector::Constant(kActive, kNaN);
  // The simulator's own evaluation: M and n from one ReducedDynamics, no Christoffel matrix.
  return JointVector(spm4b::forward_dynamics(p_, *full, active_of(dq), active_of(tau)));
}

JointVector Model::inverse_dynamics(const JointVector& q, const JointVector& dq, const JointVector& ddq) const {
  check_size(dq, "dq");
  check_size(ddq, "ddq");
  const auto full = posture(q);
  if (!full) return JointVector::Constant(kActive, kNaN);
  const ReducedDynamics rd(p_, *full);
  return JointVector(rd.mass_matrix() * active_of(ddq) + rd.velocity_product(active_of(dq)));  // G = 0
}

JointVector Model::gravity(const JointVector& q) const {
  check_size(q, "q");
  return JointVector::Zero(kActive);
}

double Model::potential_energy(const JointVector& q) const {
  check_size(q, "q");
  return 0.0;
}

RobotModelEntry model_entry() {
  return {.name = "spm4b",
          .summary = "the 4B-SPM spherical parallel rehabilitation robot on its 3 motor angles (seed 000; docs/models.md)",
          .make = [] { return std::unique_ptr<RobotModel>(std::make_unique<Model>()); },
          .device = "spm4b_closed_chain"};  // no nominal_friction: seed 000 states a frictionless mechanism
}

}  // namespace teleop::robots::spm4b
