// The 4B-SPM simulator's fast step (leg-blocked Jacobians, A factored by leg elimination, stage
// guesses' sin/cos turned) against a slow reference built only from the dense free functions
// (constraint_jacobian, point_jacobian, point_bias, constraint_bias: 6 x 9 and 18 x 9 matrices,
// full-pivoting LU, the SVD of A at every step) and RK4: the same equations, integrated by RK4 there
// and by the step's 4th-order Runge-Kutta-Nystrom variant here (robots/spm4b.hpp), so the two
// trajectories differ by the methods' errors (~1e-13 at 1 ms) and Newton's tolerance, and the Type-II
// decision is the SVD's at every step.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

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
// for 3 s: the fast step stays on the RK4 reference trajectory within 1e-12 rad, rad/s. Both solve
// the same equations by 4th-order methods and each Newton solve stops at |F| <= 1e-14 m^2 (~1e-13 rad
// of passive angle), so they differ by those methods' errors and that tolerance (~2e-13 here);
// 1e-12 leaves room for other compilers' rounding and is of the order of RK4's own error at 1 ms on
// this run (the reference at 1 ms against itself at 0.5 ms, printed: ~3e-13), i.e. within the
// integration tolerance.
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

/// Max |theta - theta_ref|, |dtheta - dtheta_ref| over 1 s [rad, rad/s] of the simulator driven by a
/// torque held over 16 ms blocks (a PD hold around an oscillating target, from the run's own state
/// at each block's start) with the block's steps `split` [s], against `reference` split the same way.
template <typename Step>
double block_run_error(const Parameters& p, const std::vector<double>& split, Step&& reference) {
  Spm4bSimulator sim(p, Active(0.2, -0.1, 0.15));
  double worst = 0.0;
  for (int b = 0; b < 62; ++b) {  // 62 blocks of 16 ms
    const double s = std::sin(0.1 * b);
    const Active tau = 0.5 * (Active(0.2 * s, -0.15 * s, 0.1 * s) - sim.theta()) - 0.1 * sim.dtheta();
    for (const double dt : split) EXPECT_EQ(sim.step(tau, dt), StepStatus::kOk) << "block " << b;
    const std::pair<Active, Active> ref = reference(tau);
    worst = std::max({worst, (sim.theta() - ref.first).cwiseAbs().maxCoeff(),
                      (sim.dtheta() - ref.second).cwiseAbs().maxCoeff()});
  }
  return worst;
}

// The step's integrator (Nystrom with the shared posture's h^3 term from the last step, so two
// postures per step) is of order 4: against a fine run (1/32 of a block per step), halving the step
// divides the error by ~16 (a third-order method: 8), also when the step changes within a block; and
// at 4 ms it is no less accurate than RK4 (the dense reference) at 4 ms.
TEST(Spm4bStep, IntegratorIsFourthOrderAndAsAccurateAsRk4) {
  const Parameters p;
  const double block = 16e-3;
  std::vector<std::pair<Active, Active>> fine_states;
  {
    Spm4bSimulator fine(p, Active(0.2, -0.1, 0.15));
    const std::vector<double> split(32, block / 32);
    block_run_error(p, split, [&](const Active& tau) {
      for (const double dt : split) fine.step(tau, dt);
      fine_states.emplace_back(fine.theta(), fine.dtheta());
      return fine_states.back();
    });
  }
  auto against_fine = [&](const std::vector<double>& split) {
    std::size_t b = 0;
    return block_run_error(p, split, [&](const Active&) { return fine_states.at(b++); });
  };
  const double e16 = against_fine({block}), e8 = against_fine({block / 2, block / 2}),
               e4 = against_fine(std::vector<double>(4, block / 4));
  const double mixed = against_fine({block / 2, block / 4, block / 4});
  DenseReference rk4(p);
  rk4.dtheta = Active(0.2, -0.1, 0.15);
  std::size_t b = 0;
  double rk4_e4 = 0.0;
  for (; b < fine_states.size(); ++b) {
    const double s = std::sin(0.1 * static_cast<double>(b));
    const Active tau = 0.5 * (Active(0.2 * s, -0.15 * s, 0.1 * s) - rk4.theta) - 0.1 * rk4.dtheta;
    for (int k = 0; k < 4; ++k) ASSERT_FALSE(rk4.step(tau, block / 4));
    rk4_e4 = std::max({rk4_e4, (rk4.theta - fine_states[b].first).cwiseAbs().maxCoeff(),
                       (rk4.dtheta - fine_states[b].second).cwiseAbs().maxCoeff()});
  }
  std::printf("against 0.5 ms steps over 1 s: 16 ms %.2e, 8 ms %.2e, 4 ms %.2e (ratios %.1f, %.1f); 8+4+4 ms "
              "%.2e; RK4 at 4 ms %.2e (rad, rad/s)\n", e16, e8, e4, e16 / e8, e8 / e4, mixed, rk4_e4);
  EXPECT_GT(e16 / e8, 10.0);
  EXPECT_GT(e8 / e4, 10.0);
  EXPECT_LT(mixed, e8);  // a shorter step after a longer one: between the 8 ms and 4 ms runs
  EXPECT_GT(mixed, e4);
  EXPECT_LT(e4, rk4_e4);
}

}  // namespace
}  // namespace teleop::robots::spm4b
