// The 4B-SPM simulator's fast step (leg-blocked Jacobians, A factored by leg elimination, stage
// guesses' sin/cos turned) against a slow reference built only from the dense free functions
// (constraint_jacobian, point_jacobian, point_bias, constraint_bias: 6 x 9 and 18 x 9 matrices,
// full-pivoting LU, the SVD of A at every step): the same RK4 on the same equations, so the two
// trajectories differ by round-off only, and the Type-II decision is the SVD's at every step.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>

#include "robots/spm4b.hpp"

namespace teleop::robots::spm4b {
namespace {

/// Dense Newton on F(theta, x) = 0 in x: full-pivoting LU of the dense A at every iterate.
Passive dense_solve(const Parameters& p, const Active& theta, Passive x) {
  for (int it = 0; it < 20; ++it) {
    const Angles q = join(theta, x);
    const Constraints F = constraints(p, q);
    if (F.cwiseAbs().maxCoeff() <= p.newton_tolerance) return x;
    x -= passive_jacobian(p, q).fullPivLu().solve(F);
  }
  ADD_FAILURE() << "dense Newton did not converge at theta " << theta.transpose();
  return x;
}

/// ddtheta = M^-1 (tau - n) from the dense Jacobians (the equations of ReducedDynamics, written out).
Active dense_acceleration(const Parameters& p, const Angles& q, const Active& dtheta, const Active& tau) {
  const ConstraintJacobian JF = constraint_jacobian(p, q);
  const Eigen::FullPivLU<PassiveJacobian> lu(JF.rightCols<kPassive>());
  const Sensitivity G = -lu.solve(JF.leftCols<kActive>());
  Eigen::Matrix<double, kAngles, kActive> S;
  S << Eigen::Matrix3d::Identity(), G;
  const PointJacobian J = point_jacobian(p, q);
  const Eigen::Matrix<double, 18, 3> JS = J * S;
  const Angles dq = S * dtheta;
  Angles s = Angles::Zero();
  s.tail<kPassive>() = -lu.solve(constraint_bias(p, q, dq));
  const Active n = JS.transpose() * (J * s + point_bias(p, q, dq));
  return (JS.transpose() * JS).ldlt().solve(tau - n);
}

/// The reference simulator: RK4 on (theta, dtheta), every stage's x by dense Newton from the
/// first-order predictor, projection at the end, Type-II by the SVD of A and the sign of det A.
struct DenseReference {
  Parameters p;
  Active theta = Active::Zero(), dtheta = Active::Zero();
  Passive x;
  double det_sign;
  explicit DenseReference(const Parameters& params) : p(params), x(dense_solve(p, theta, reference_passive(p))) {
    det_sign = passive_jacobian(p, join(theta, x)).determinant() > 0 ? 1.0 : -1.0;
  }
  /// One step; returns true where the reference flags the Type-II singularity.
  bool step(const Active& tau, double dt) {
    const Sensitivity G = sensitivity(p, join(theta, x));
    auto accel = [&](const Active& th, const Active& w) {
      return dense_acceleration(p, join(th, dense_solve(p, th, x + G * (th - theta))), w, tau);
    };
    const Active k1x = dtheta, k1v = dense_acceleration(p, join(theta, x), dtheta, tau);
    const Active k2x = dtheta + 0.5 * dt * k1v, k2v = accel(theta + 0.5 * dt * k1x, k2x);
    const Active k3x = dtheta + 0.5 * dt * k2v, k3v = accel(theta + 0.5 * dt * k2x, k3x);
    const Active k4x = dtheta + dt * k3v, k4v = accel(theta + dt * k3x, k4x);
    const Active theta_new = theta + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    dtheta += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    x = dense_solve(p, theta_new, x + G * (theta_new - theta));
    theta = theta_new;
    const PassiveJacobian A = passive_jacobian(p, join(theta, x));
    const Eigen::JacobiSVD<PassiveJacobian> svd(A);
    const double ratio = svd.singularValues()(kPassive - 1) / svd.singularValues()(0);
    return ratio < p.singularity_threshold || (A.determinant() > 0 ? 1.0 : -1.0) != det_sign;
  }
};

// The leg elimination solves, and gives det A and |A^-1|_F, as a full-pivoting LU of the dense A
// does, at postures across the workspace and next to the singularity (det A's sign decides Type-II).
TEST(Spm4bStep, LegEliminationMatchesTheDenseLu) {
  const Parameters p;
  Passive x = reference_passive(p);
  int postures = 0;
  for (int k = 0; k <= 9000; k += 50) {  // toward and past the singularity along (1, 1, -1)
    const Active theta = k * 1e-4 * Active(1, 1, -1);
    const PassiveSolution sol = solve_passive(p, theta, x);
    if (!sol.converged) break;
    x = sol.x;
    const PassiveJacobian A = passive_jacobian(p, join(theta, x));
    const detail::LegElimination factor(A);
    const Eigen::FullPivLU<PassiveJacobian> lu(A);
    const Passive r = Passive::LinSpaced(-1.0, 2.0);
    const double scale = lu.solve(r).norm();
    EXPECT_LT((factor.solve(r) - lu.solve(r)).norm(), 1e-9 * scale) << theta.transpose();
    EXPECT_NEAR(factor.determinant(), lu.determinant(), 1e-10 * std::abs(lu.determinant()) + 1e-300);
    EXPECT_EQ(factor.determinant() > 0, lu.determinant() > 0) << theta.transpose();
    EXPECT_NEAR(factor.inverse_norm(), lu.inverse().norm(), 1e-9 * lu.inverse().norm());
    ++postures;
  }
  EXPECT_GT(postures, 100);
}

// A representative torque profile (oscillating motor torques around a PD hold, up to 0.3 N m)
// for 3 s: the fast step stays on the reference trajectory within 1e-12 rad, rad/s. Both solve
// the same equations by the same RK4 and each Newton solve stops at |F| <= 1e-14 m^2 (~1e-13 rad
// of passive angle), so they differ by that tolerance (~2e-13 here: the chord and the dense Newton stop
// at different iterates within it); 1e-12 leaves room for other
// compilers' rounding and is of the order of RK4's own error at 1 ms on this run (the reference at
// 1 ms against itself at 0.5 ms, printed: ~3e-13), i.e. within the integration tolerance.
TEST(Spm4bStep, TrajectoryMatchesTheDenseReference) {
  const Parameters p;
  const Active dtheta0(0.2, -0.1, 0.15);
  Spm4bSimulator sim(p, dtheta0);
  DenseReference ref(p), fine(p);
  ref.dtheta = fine.dtheta = dtheta0;
  const double dt = 1e-3;
  double worst = 0.0, rk4_error = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double s = std::sin(2e-3 * k);
    const Active tau = Active(0.3 * s, -0.2 * s, 0.1 * s) - 0.8 * ref.theta - 0.1 * ref.dtheta;
    ASSERT_EQ(sim.step(tau, dt), StepStatus::kOk) << "step " << k;
    ASSERT_FALSE(ref.step(tau, dt)) << "step " << k;
    ASSERT_FALSE(fine.step(tau, 0.5 * dt) || fine.step(tau, 0.5 * dt)) << "step " << k;
    worst = std::max({worst, (sim.theta() - ref.theta).cwiseAbs().maxCoeff(),
                      (sim.dtheta() - ref.dtheta).cwiseAbs().maxCoeff(), (sim.passive() - ref.x).cwiseAbs().maxCoeff()});
    rk4_error = std::max({rk4_error, (fine.theta - ref.theta).cwiseAbs().maxCoeff(),
                          (fine.dtheta - ref.dtheta).cwiseAbs().maxCoeff()});
  }
  std::printf("fast step vs dense reference, 3 s at 1 ms: max |difference| %.2e; RK4's own error (1 ms vs 0.5 ms) "
              "%.2e (rad, rad/s)\n", worst, rk4_error);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(ref.theta.cwiseAbs().maxCoeff(), 0.05);  // it moved
}

// Driven toward and through the Type-II threshold, the fast step faults at exactly the step where
// the reference's SVD (sigma_min / sigma_max < threshold) or det A's sign change first says so.
TEST(Spm4bStep, TypeIIFaultAtTheSameStepAsTheSvd) {
  const Parameters p;
  Spm4bSimulator sim(p);
  DenseReference ref(p);
  const Active target(1, 1, -1);  // past the singularity along the seed's step direction
  int fast_step = -1, ref_step = -1;
  for (int k = 0; k < 20000 && (fast_step < 0 || ref_step < 0); ++k) {
    // The same torque for both (from the reference's state), so the decisions see one trajectory.
    const Active tau = 0.5 * (target - ref.theta) - 0.2 * ref.dtheta;
    if (fast_step < 0) {
      const StepStatus st = sim.step(tau, 1e-3);
      ASSERT_NE(st, StepStatus::kLossOfAssembly) << "step " << k;
      if (st == StepStatus::kTypeIISingularity) fast_step = k;
    }
    if (ref_step < 0 && ref.step(tau, 1e-3)) ref_step = k;
  }
  std::printf("Type-II fault: fast step at step %d, dense SVD reference at step %d\n", fast_step, ref_step);
  EXPECT_GT(ref_step, 0);
  EXPECT_EQ(fast_step, ref_step);
}

}  // namespace
}  // namespace teleop::robots::spm4b
