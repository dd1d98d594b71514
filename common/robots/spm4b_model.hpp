#pragma once
/// The 4B-SPM (robots/spm4b.hpp) as a RobotModel on its three motor angles, so that controllers,
/// the linearisation and the launcher treat it like the serial robots.
///
/// What differs from a serial robot, and why:
/// - Every quantity needs the passive angles x(theta), a Newton solve. The model keeps the last
///   solution (mutex-guarded, so const calls stay thread-safe) and continues from it in steps of at
///   most kContinuationStep, so the assembly branch never jumps; a fresh model starts from the
///   symmetric reference posture at theta = 0 (spm4b::reference_passive).
/// - Where the mechanism does not assemble near that branch, or is Type-II singular, there is no
///   model: mass_matrix(), coriolis_matrix(), forward_kinematics(), jacobian() return NaN there
///   (callers that must not act on it check allFinite(); a controller's NaN torque never passes the
///   plant's command check). assembles() says whether theta is inside the model's domain.
/// - No gravity (seed 000 section 2.3): gravity() = 0, potential_energy() = 0.
/// - The "tip" is the platform centre (C1 + C2 + C3) / 3 [m]. It moves on a sphere about O, so the
///   task space is two-dimensional and inverse_kinematics() offers nothing: the 4B-SPM is
///   commanded in joint space.
/// - limits(): a validation box |theta_i| <= 1 rad (the seed gives no joint limits; its largest
///   experiment overshoots to ~0.98 rad) and a motor torque guard of 10 N m (the seed gives none;
///   its designs need < 1 N m). The box is not a mechanical stop: the non-singular, assembled set is
///   not a box, and the simulator (robots/simulated_device.hpp) reports leaving it.
#include <mutex>

#include "robots/robot_model.hpp"
#include "robots/spm4b.hpp"

namespace teleop::robots::spm4b {

/// Largest motor-angle change [rad, max norm] between two Newton solves of a continuation.
inline constexpr double kContinuationStep = 0.05;

/// Passive angles at theta continued from a solved posture (theta_from, x_from) along the straight
/// line in steps of at most kContinuationStep; converged = false if a step fails or ends singular.
PassiveSolution continue_passive(const Parameters& p, const Active& theta_from, const Passive& x_from,
                                 const Active& theta);

/// Platform centre (C1 + C2 + C3) / 3 [m] of an assembled posture q = [theta; x].
Vector3 platform_centre(const Parameters& p, const Angles& q);
/// d(platform centre)/d theta [m/rad] at an assembled posture (passive velocities dx = G dtheta).
TaskJacobian platform_centre_jacobian(const Parameters& p, const Angles& q);
/// The same two from posture terms already computed (no trigonometry, no LU).
Vector3 platform_centre(const ReducedDynamics& posture);
TaskJacobian platform_centre_jacobian(const ReducedDynamics& posture);

class Model final : public RobotModel {
 public:
  explicit Model(const Parameters& p = {});

  std::string_view name() const override { return "spm4b"; }
  int dof() const override { return kActive; }
  Vector3 forward_kinematics(const JointVector& q) const override;
  TaskJacobian jacobian(const JointVector& q) const override;
  /// Always nullopt: the platform centre does not determine the posture (see the file comment).
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override;
  JointMatrix mass_matrix(const JointVector& q) const override;
  /// Christoffel-symbol C of the reduced inertia M(theta). n(theta, dtheta) = C dtheta is a
  /// quadratic form in dtheta, so its symbols come exactly from six evaluations of n by
  /// polarisation (no differentiation of M): c_ijk = (n_i(e_j + e_k) - n_i(e_j) - n_i(e_k)) / 2.
  JointMatrix coriolis_matrix(const JointVector& q, const JointVector& dq) const override;
  /// M^-1 (tau - n) from one ReducedDynamics (as the simulator evaluates it); NaN where there is
  /// no model.
  JointVector forward_dynamics(const JointVector& q, const JointVector& dq, const JointVector& tau) const override;
  /// M ddq + n, no Christoffel matrix formed; NaN where there is no model.
  JointVector inverse_dynamics(const JointVector& q, const JointVector& dq, const JointVector& ddq) const override;
  JointVector gravity(const JointVector& q) const override;
  double potential_energy(const JointVector& q) const override;
  const JointLimits& limits() const override { return limits_; }

  /// The full posture [theta; x(theta)] on the continued branch, or nullopt where the mechanism does
  /// not assemble or is Type-II singular (inverse condition below the threshold).
  std::optional<Angles> posture(const JointVector& theta) const;
  /// posture(theta).has_value().
  bool assembles(const JointVector& theta) const { return posture(theta).has_value(); }
  const Parameters& parameters() const { return p_; }

 private:
  Parameters p_;
  JointLimits limits_;
  mutable std::mutex cache_mutex_;
  mutable Active cached_theta_ = Active::Zero();
  mutable Passive cached_x_;
};

}  // namespace teleop::robots::spm4b
