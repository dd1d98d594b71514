// 4B-SPM (seed 000): constraint closure, Jacobians against central differences, reduced dynamics
// identities, energy conservation, the seed's linearisation at theta = 0, singularity detection.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>

#include "robots/spm4b.hpp"

namespace teleop::robots::spm4b {
namespace {

/// Solves the passive angles at theta by continuation from the reference posture in n steps.
PassiveSolution continue_to(const Parameters& p, const Active& theta, int n = 20) {
  PassiveSolution s;
  s.x = reference_passive(p);
  for (int k = 1; k <= n; ++k) {
    s = solve_passive(p, theta * (static_cast<double>(k) / n), s.x);
    if (!s.converged) return s;
  }
  return s;
}

Angles assembled(const Parameters& p, const Active& theta) {
  const PassiveSolution s = continue_to(p, theta);
  EXPECT_TRUE(s.converged) << theta.transpose();
  return join(theta, s.x);
}

std::vector<Active> test_postures() {
  return {Active(0, 0, 0), Active(0.1, 0.1, -0.1), Active(0.3, -0.2, 0.1), Active(-0.4, 0.25, 0.35),
          Active(0.7, 0.7, -0.7), Active(0.6, 0.0, 0.0)};
}

TEST(Spm4b, ReferencePostureIsSymmetricAndAssembled) {
  const Parameters p;
  const Passive x = reference_passive(p);
  const Angles q = join(Active::Zero(), x);
  const Points P = positions(p, q);
  const double res = constraints(p, q).cwiseAbs().maxCoeff();
  std::printf("reference posture: psi = %.8f rad, eta = %.8f rad, max|F| = %.2e m^2\n", x(0), x(1), res);
  std::printf("  B1 = (%.6f, %.6f, %.6f) m, C1 = (%.6f, %.6f, %.6f) m, sigma_min/sigma_max(A) = %.4f\n",
              P.B[0].x(), P.B[0].y(), P.B[0].z(), P.C[0].x(), P.C[0].y(), P.C[0].z(), inverse_condition(p, q));
  EXPECT_LT(res, 1e-15);
  // C1 above the equator at h/sqrt3 from the z axis; B1 above A1 (knee up).
  EXPECT_NEAR(P.C[0].x(), p.h / std::sqrt(3.0), 1e-15);
  EXPECT_GT(P.C[0].z(), 0.0);
  EXPECT_GT(P.B[0].z(), 0.0);
  // Legs 2 and 3 are leg 1 turned by +-120 deg about z.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(p.beta[1], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((R * P.C[0] - P.C[1]).norm(), 1e-15);
  EXPECT_LT((R * R * P.C[0] - P.C[2]).norm(), 1e-15);
  EXPECT_LT((R * P.B[0] - P.B[1]).norm(), 1e-15);
}

TEST(Spm4b, PositionsMatchTheSeedFormulasForLeg2) {
  // Seed positions() for leg 2 with alpha2 = 90 deg, beta2 = 120 deg, transcribed term by term.
  const Parameters p;
  Angles q;
  q << 0.2, -0.3, 0.15, 0.1, -0.4, 0.25, 0.6, -0.2, 0.3;
  const double th = q(1), ps = q(5), et = q(6), al = std::numbers::pi / 2, be = p.beta[1];
  const double a = p.a, b = p.b, c = p.c;
  using std::cos, std::sin;
  const Eigen::Vector3d A2(a * sin(al) * cos(be), a * sin(al) * sin(be), a * cos(al));
  const Eigen::Vector3d B2(-b * cos(al) * cos(be) * cos(th) * cos(ps) - b * sin(al) * cos(be) * sin(ps) +
                               b * sin(be) * sin(th) * cos(ps) + A2.x(),
                           -b * cos(al) * sin(be) * cos(th) * cos(ps) - b * sin(al) * sin(be) * sin(ps) -
                               b * cos(be) * sin(th) * cos(ps) + A2.y(),
                           -b * cos(al) * sin(ps) + b * sin(al) * cos(th) * cos(ps) + A2.z());
  const double k1 = c * cos(et) * cos(th) * sin(ps) + c * sin(et) * cos(th) * cos(ps) - b * cos(th) * cos(ps);
  const double k2 = c * cos(et) * cos(ps) - c * sin(et) * sin(ps) + b * sin(ps);
  const double k3 = c * cos(et) * sin(th) * sin(ps) + c * sin(et) * sin(th) * cos(ps) - b * sin(th) * cos(ps);
  const Eigen::Vector3d C2(cos(al) * cos(be) * k1 - sin(al) * cos(be) * k2 - sin(be) * k3 + A2.x(),
                           cos(al) * sin(be) * k1 - sin(al) * sin(be) * k2 + cos(be) * k3 + A2.y(),
                           -cos(al) * k2 - sin(al) * k1 + A2.z());
  const Points P = positions(p, q);
  EXPECT_LT((P.B[1] - B2).norm(), 1e-15);
  EXPECT_LT((P.C[1] - C2).norm(), 1e-15);
}

TEST(Spm4b, ForwardKinematicsClosesTheConstraints) {
  const Parameters p;
  for (const Active& th : test_postures()) {
    const PassiveSolution s = continue_to(p, th);
    const PassiveSolution again = solve_passive(p, th, s.x);  // restart at a solution: 0 iterations
    std::printf("theta = (%+.2f %+.2f %+.2f): converged %d, last solve %d iterations, max|F| = %.2e m^2\n",
                th(0), th(1), th(2), s.converged, s.iterations, s.residual);
    ASSERT_TRUE(s.converged);
    EXPECT_LT(constraints(p, join(th, s.x)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_EQ(again.iterations, 0);
  }
  // A cold start (iterations from the reference guess, not from the previous solution).
  const PassiveSolution cold = solve_passive(p, Active(0.1, 0.1, -0.1), reference_passive(p));
  std::printf("cold start to (0.1, 0.1, -0.1): %d iterations, max|F| = %.2e\n", cold.iterations, cold.residual);
  EXPECT_TRUE(cold.converged);
}

TEST(Spm4b, ContinuationStaysOnTheBranch) {
  // Out to (0.5, -0.3, 0.2) and back in 1 mrad steps: the passive angles return to the reference
  // posture, so no step jumped to another assembly mode.
  const Parameters p;
  const Active target(0.5, -0.3, 0.2);
  Passive x = reference_passive(p);
  double max_jump = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const double s = k <= 500 ? k / 500.0 : (1000 - k) / 500.0;
    const PassiveSolution sol = solve_passive(p, s * target, x);
    ASSERT_TRUE(sol.converged) << k;
    max_jump = std::max(max_jump, (sol.x - x).cwiseAbs().maxCoeff());
    x = sol.x;
  }
  const double back = (x - reference_passive(p)).cwiseAbs().maxCoeff();
  std::printf("round trip: max |x_k - x_{k-1}| = %.2e rad, |x_end - x_ref| = %.2e rad\n", max_jump, back);
  EXPECT_LT(back, 1e-12);
  EXPECT_LT(max_jump, 0.02);
}

TEST(Spm4b, JacobiansMatchCentralDifferences) {
  const Parameters p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_J = 0.0, worst_F = 0.0, worst_bP = 0.0, worst_bF = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Angles q, dq;
    for (int i = 0; i < kAngles; ++i) {
      q(i) = u(rng);
      dq(i) = u(rng);
    }
    const double eps = 1e-6;
    PointJacobian J_fd;
    ConstraintJacobian JF_fd;
    for (int i = 0; i < kAngles; ++i) {
      Angles e = Angles::Zero();
      e(i) = eps;
      J_fd.col(i) = (point_stack(p, q + e) - point_stack(p, q - e)) / (2 * eps);
      JF_fd.col(i) = (constraints(p, q + e) - constraints(p, q - e)) / (2 * eps);
    }
    // Bias terms: d/ds [J(q + s dq) dq] at s = 0.
    const PointStack bP_fd = (point_jacobian(p, q + eps * dq) - point_jacobian(p, q - eps * dq)) * dq / (2 * eps);
    const Constraints bF_fd =
        (constraint_jacobian(p, q + eps * dq) - constraint_jacobian(p, q - eps * dq)) * dq / (2 * eps);
    worst_J = std::max(worst_J, (point_jacobian(p, q) - J_fd).cwiseAbs().maxCoeff());
    worst_F = std::max(worst_F, (constraint_jacobian(p, q) - JF_fd).cwiseAbs().maxCoeff());
    worst_bP = std::max(worst_bP, (point_bias(p, q, dq) - bP_fd).cwiseAbs().maxCoeff());
    worst_bF = std::max(worst_bF, (constraint_bias(p, q, dq) - bF_fd).cwiseAbs().maxCoeff());
    // A and Bm are the blocks of dF/dq.
    const ConstraintJacobian JF = constraint_jacobian(p, q);
    EXPECT_EQ(passive_jacobian(p, q), JF.rightCols<kPassive>());
    EXPECT_EQ(active_jacobian(p, q), JF.leftCols<kActive>());
  }
  std::printf("max |analytic - central difference| (h = 1e-6): J_P %.1e m, dF/dq %.1e m^2, "
              "(dJ_P/dt)dq %.1e m, gamma %.1e m^2\n",
              worst_J, worst_F, worst_bP, worst_bF);
  // Central differences are good to ~1e-10 here; a wrong term would be O(0.1).
  EXPECT_LT(worst_J, 1e-8);
  EXPECT_LT(worst_F, 1e-8);
  EXPECT_LT(worst_bP, 1e-8);
  EXPECT_LT(worst_bF, 1e-8);
}

TEST(Spm4b, SensitivityGivesConstraintPreservingVelocities) {
  const Parameters p;
  const Angles q = assembled(p, Active(0.3, -0.2, 0.1));
  const Sensitivity G = sensitivity(p, q);
  // dF/dt = Bm dtheta + A G dtheta = 0 for every dtheta.
  const double err = (active_jacobian(p, q) + passive_jacobian(p, q) * G).cwiseAbs().maxCoeff();
  // And G is the derivative of the FK solution: central difference of solve_passive.
  const double eps = 1e-6;
  double fd_err = 0.0;
  for (int i = 0; i < kActive; ++i) {
    const Active e = Active::Unit(i) * eps;
    const Passive xp = solve_passive(p, active_part(q) + e, passive_part(q)).x;
    const Passive xm = solve_passive(p, active_part(q) - e, passive_part(q)).x;
    fd_err = std::max(fd_err, (G.col(i) - (xp - xm) / (2 * eps)).cwiseAbs().maxCoeff());
  }
  std::printf("|Bm + A G| = %.1e, |G - d(FK)/dtheta (central diff)| = %.1e\n", err, fd_err);
  EXPECT_LT(err, 1e-14);
  EXPECT_LT(fd_err, 1e-7);
}

TEST(Spm4b, SeedLinearisationAtThetaZero) {
  // Seed: lower block of B_ss = M(0)^-1.
  const Parameters p;
  const Angles q = join(Active::Zero(), reference_passive(p));
  const ReducedMatrix Minv = reduced_mass_matrix(p, q).inverse();
  Eigen::Matrix3d seed;
  seed << 11.7701, 2.7854, 2.7854, 2.7854, 11.7701, 2.7854, 2.7854, 2.7854, 11.7701;
  std::printf("M(0)^-1 = [%.6f %.6f %.6f; %.6f %.6f %.6f; %.6f %.6f %.6f]\n", Minv(0, 0), Minv(0, 1), Minv(0, 2),
              Minv(1, 0), Minv(1, 1), Minv(1, 2), Minv(2, 0), Minv(2, 1), Minv(2, 2));
  std::printf("max |M(0)^-1 - seed| = %.2e\n", (Minv - seed).cwiseAbs().maxCoeff());
  EXPECT_LT((Minv - seed).cwiseAbs().maxCoeff(), 1e-3);
  // At rest the velocity-product term vanishes (the seed's A_ss velocity block comes from its
  // finite-difference linearisation at a non-zero velocity; not reproduced here).
  EXPECT_LT(velocity_product(p, q, Active::Zero()).norm(), 1e-15);
  // The seed forms M = a_qd - a_xd G - G^T c_qd + G^T c_xd G with G = -A^-1 B (cross terms with the
  // opposite sign to [I; G]^T H [I; G]); harmless, because the cross inertia H_theta,x = J_theta^T J_x
  // vanishes identically: theta moves each point normal to its leg plane, psi and eta within it.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double cross = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Angles qr;
    for (int i = 0; i < kAngles; ++i) qr(i) = u(rng);
    const PointJacobian J = point_jacobian(p, qr);
    cross = std::max(cross, (J.leftCols<kActive>().transpose() * J.rightCols<kPassive>()).cwiseAbs().maxCoeff());
  }
  std::printf("max |J_theta^T J_x| over 10 random q = %.1e kg m^2\n", cross);
  EXPECT_LT(cross, 1e-16);
}

TEST(Spm4b, ReducedMassMatrixIsSymmetricPositiveDefinite) {
  const Parameters p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  double min_eig = 1e9, max_eig = 0.0, max_asym = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Active th = trial == 0 ? Active::Zero() : Active(u(rng), u(rng), u(rng));
    const ReducedMatrix M = reduced_mass_matrix(p, assembled(p, th));
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<ReducedMatrix>(M).eigenvalues();
    if (trial == 0) std::printf("theta = 0: eig M = %.6f %.6f %.6f kg m^2\n", ev(0), ev(1), ev(2));
    max_asym = std::max(max_asym, (M - M.transpose()).cwiseAbs().maxCoeff());
    min_eig = std::min(min_eig, ev(0));
    max_eig = std::max(max_eig, ev(2));
    EXPECT_GT(ev(0), 0.0) << th.transpose();
  }
  std::printf("30 postures in [-0.4, 0.4]^3: eig M in [%.4f, %.4f] kg m^2, max asymmetry %.1e\n", min_eig, max_eig,
              max_asym);
  EXPECT_EQ(max_asym, 0.0);
}

TEST(Spm4b, KineticEnergyMatchesPointVelocitiesFromPositions) {
  // T = dtheta^T M dtheta / 2 against 0.5 sum |v_i|^2, v_i from central differences in time of the
  // point positions along theta(t) = theta0 + t dtheta (FK re-solved at t = +-dt).
  const Parameters p;
  const Active th0(0.2, -0.1, 0.3), w(0.4, 0.3, -0.5);
  const Angles q0 = assembled(p, th0);
  const double dt = 1e-5;
  const PointStack Pp = point_stack(p, join(th0 + dt * w, solve_passive(p, th0 + dt * w, passive_part(q0)).x));
  const PointStack Pm = point_stack(p, join(th0 - dt * w, solve_passive(p, th0 - dt * w, passive_part(q0)).x));
  const double T_fd = 0.5 * ((Pp - Pm) / (2 * dt)).squaredNorm();
  const double T_M = 0.5 * w.dot(reduced_mass_matrix(p, q0) * w);
  std::printf("T from M: %.10f J, from positions: %.10f J, rel. diff %.1e\n", T_M, T_fd, std::abs(T_M - T_fd) / T_M);
  EXPECT_NEAR(T_M, T_fd, 1e-7 * T_M);
}

TEST(Spm4b, VelocityProductMatchesLagrangeFromTheReducedEnergy) {
  // For T = dtheta^T M(theta) dtheta / 2 the Lagrange equations give
  // n = (dM/dt) dtheta - 0.5 d/dtheta (dtheta^T M dtheta); M(theta) by central differences.
  const Parameters p;
  const Active th0(0.25, 0.1, -0.3), w(0.5, -0.7, 0.4);
  const Angles q0 = assembled(p, th0);
  const double eps = 1e-6;
  auto M_at = [&](const Active& th) {
    return reduced_mass_matrix(p, join(th, solve_passive(p, th, passive_part(q0)).x));
  };
  const ReducedMatrix Mdot = (M_at(th0 + eps * w) - M_at(th0 - eps * w)) / (2 * eps);
  Active grad;
  for (int i = 0; i < kActive; ++i) {
    const Active e = Active::Unit(i) * eps;
    grad(i) = 0.5 * (w.dot(M_at(th0 + e) * w) - w.dot(M_at(th0 - e) * w)) / (2 * eps);
  }
  const Active n_fd = Mdot * w - grad;
  const Active n = velocity_product(p, q0, w);
  std::printf("n = (%.8f %.8f %.8f), Lagrange/central diff = (%.8f %.8f %.8f) N m\n", n(0), n(1), n(2), n_fd(0),
              n_fd(1), n_fd(2));
  EXPECT_LT((n - n_fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, n.norm()));
  // Power balance: dT/dt = dtheta . tau for any tau (here via forward_dynamics).
  const Active tau(0.01, -0.02, 0.015);
  const Active dd = forward_dynamics(p, q0, w, tau);
  const double dTdt = w.dot(reduced_mass_matrix(p, q0) * dd) + 0.5 * w.dot(Mdot * w);
  EXPECT_NEAR(dTdt, w.dot(tau), 1e-7);
}

TEST(Spm4b, EnergyIsConservedWithoutControlFor10s) {
  const Parameters p;
  struct Run {
    double max_drift = 0.0, max_res = 0.0, min_ic = 1.0, t_end = 0.0;
    StepStatus status = StepStatus::kOk;
  };
  auto coast = [&](const Active& w0, double duration) {
    Spm4bSimulator sim(p, w0);
    const double T0 = sim.kinetic_energy();
    Run r;
    while (sim.time() < duration - 1e-9) {
      r.status = sim.step(Active::Zero(), 1e-3);  // dt = 1 ms
      if (r.status != StepStatus::kOk) break;
      r.max_drift = std::max(r.max_drift, std::abs(sim.kinetic_energy() - T0) / T0);
      r.max_res = std::max(r.max_res, sim.residual());
      r.min_ic = std::min(r.min_ic, sim.inverse_condition());
    }
    r.t_end = sim.time();
    std::printf("coasting from dtheta = (%.2f %.2f %.2f) rad/s, tau = 0, dt = 1 ms: %.3f s, status %d, max rel. "
                "energy drift %.2e, max constraint residual %.1e m^2, min sigma ratio %.3f\n",
                w0(0), w0(1), w0(2), r.t_end, static_cast<int>(r.status), r.max_drift, r.max_res, r.min_ic);
    return r;
  };
  const Run slow = coast(Active(0.05, -0.03, 0.02), 10.0);
  EXPECT_EQ(slow.status, StepStatus::kOk);
  EXPECT_NEAR(slow.t_end, 10.0, 1e-6);
  EXPECT_LT(slow.max_drift, 1e-6);
  EXPECT_LT(slow.max_res, p.newton_tolerance);
  // Four times faster: it coasts into the singular region (flagged after ~8 s); drift up to there.
  const Run fast = coast(Active(0.2, -0.1, 0.05), 10.0);
  EXPECT_LT(fast.max_drift, 1e-6);
  EXPECT_LT(fast.max_res, p.newton_tolerance);
}

TEST(Spm4b, SingularityAlongTheSeedStepDirectionIsFlagged) {
  // The seed's large step (0.7, 0.7, -0.7) "never stabilises": along (1, 1, -1) sigma_min(A)
  // collapses a little further out. First locate it by continuation, then drive the simulator there.
  const Parameters p;
  const Active dir(1, 1, -1);
  Passive x = reference_passive(p);
  double s_flag = 0.0, det0 = passive_jacobian(p, join(Active::Zero(), x)).determinant();
  for (int k = 1; k <= 2000; ++k) {
    const double s = k * 1e-3;
    const PassiveSolution sol = solve_passive(p, s * dir, x);
    if (!sol.converged) break;
    x = sol.x;
    const Angles q = join(s * dir, x);
    if (inverse_condition(p, q) < p.singularity_threshold || passive_jacobian(p, q).determinant() * det0 < 0) {
      s_flag = s;
      break;
    }
  }
  std::printf("continuation along (1, 1, -1): singular flag at s = %.3f rad (inverse condition %.2e)\n", s_flag,
              inverse_condition(p, join(s_flag * dir, x)));
  ASSERT_GT(s_flag, 0.7);
  ASSERT_LT(s_flag, 0.9);

  // PD towards theta = 1.0 (1, 1, -1), beyond the singularity.
  Spm4bSimulator sim(p);
  StepStatus st = StepStatus::kOk;
  for (int k = 0; k < 20000 && st == StepStatus::kOk; ++k) {
    const Active tau = 0.5 * (1.0 * dir - sim.theta()) - 0.2 * sim.dtheta();
    st = sim.step(tau, 1e-3);
  }
  std::printf("simulator: status %d at t = %.3f s, theta = (%.4f %.4f %.4f), inverse condition %.2e\n",
              static_cast<int>(st), sim.time(), sim.theta()(0), sim.theta()(1), sim.theta()(2),
              sim.inverse_condition());
  EXPECT_TRUE(st == StepStatus::kTypeIISingularity || st == StepStatus::kLossOfAssembly);
  // Flagged: it refuses to step and the state stays.
  const Active frozen = sim.theta();
  EXPECT_EQ(sim.step(Active::Zero(), 1e-3), st);
  EXPECT_EQ(sim.theta(), frozen);
}

TEST(Spm4b, LossOfAssemblyIsReported) {
  // Along (1, 1, 1) the assembly ends (the passive solution folds away) a little past s = 0.8 rad.
  const Parameters p;
  const Active dir(1, 1, 1);
  Passive x = reference_passive(p);
  double s_fail = 0.0, last_ic = 0.0;
  PassiveSolution sol;
  for (int k = 1; k <= 2000; ++k) {
    const double s = k * 1e-3;
    sol = solve_passive(p, s * dir, x);
    if (!sol.converged) {
      s_fail = s;
      break;
    }
    x = sol.x;
    last_ic = inverse_condition(p, join(s * dir, x));
  }
  std::printf("continuation along (1, 1, 1): Newton fails at s = %.3f rad after %d iterations (residual %.2e m^2); "
              "inverse condition at the last solution %.2e\n",
              s_fail, sol.iterations, sol.residual, last_ic);
  EXPECT_GT(s_fail, 0.7);
  EXPECT_LT(s_fail, 0.9);
  // A jump far beyond from the last solution is refused, not landed on another branch.
  EXPECT_FALSE(solve_passive(p, 1.2 * dir, x).converged);
}

// The simulator's step reuses the legs, factors and posture terms between its Newton solves and
// stages, and integrates by its own 4th-order method (robots/spm4b.hpp); RK4 written on the free
// functions must give the same trajectory within the two methods' error at 1 ms (~3e-13 here).
TEST(Spm4b, SimulatorMatchesRk4OnTheFreeFunctions) {
  const Parameters p;
  Spm4bSimulator sim(p, Active(0.2, -0.1, 0.15));
  Active theta = Active::Zero(), dtheta(0.2, -0.1, 0.15);
  Passive x = sim.passive();
  const double dt = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {  // 3 s
    const double s = std::sin(2e-3 * k);
    const Active tau = Active(0.3 * s, -0.2 * s, 0.1 * s) - 0.8 * theta - 0.1 * dtheta;
    ASSERT_EQ(sim.step(tau, dt), StepStatus::kOk) << "step " << k;
    const Sensitivity G = sensitivity(p, join(theta, x));
    auto accel = [&](const Active& th, const Active& w, Passive& xs) {
      const PassiveSolution sol = solve_passive(p, th, x + G * (th - theta));
      EXPECT_TRUE(sol.converged);
      xs = sol.x;
      return forward_dynamics(p, join(th, xs), w, tau);
    };
    Passive xs = x;
    const Active k1x = dtheta, k1v = forward_dynamics(p, join(theta, x), dtheta, tau);
    const Active k2x = dtheta + 0.5 * dt * k1v, k2v = accel(theta + 0.5 * dt * k1x, k2x, xs);
    const Active k3x = dtheta + 0.5 * dt * k2v, k3v = accel(theta + 0.5 * dt * k2x, k3x, xs);
    const Active k4x = dtheta + dt * k3v, k4v = accel(theta + dt * k3x, k4x, xs);
    const Active theta_new = theta + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    dtheta += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    const PassiveSolution proj = solve_passive(p, theta_new, x + G * (theta_new - theta));
    ASSERT_TRUE(proj.converged);
    theta = theta_new;
    x = proj.x;
    worst = std::max({worst, (sim.theta() - theta).cwiseAbs().maxCoeff(), (sim.passive() - x).cwiseAbs().maxCoeff(),
                      (sim.dtheta() - dtheta).cwiseAbs().maxCoeff()});
  }
  std::printf("simulator vs RK4 on the free functions, 3 s at 1 ms: max |difference| %.2e (rad, rad/s)\n", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(sim.theta().cwiseAbs().maxCoeff(), 0.05);  // it moved
}

// The simulator decides Type-II from 1/(|A|_F |A^-1|_F) and runs the SVD only below the threshold.
// Along the paths into the singularity the bound stays within its proven band, and at every step
// of a drive into it the flag is exactly what the SVD and det A say.
TEST(Spm4b, ConditionBoundNeverMissesWhatTheSvdFlags) {
  const Parameters p;
  int near = 0;  // postures where the bound is below the threshold (the SVD decides)
  for (const Active& dir : {Active(1, 1, -1), Active(1, 1, 1), Active(-1, 0.5, 1), Active(1, -1, 0)}) {
    Passive x = reference_passive(p);
    for (int k = 1; k <= 20000; ++k) {
      const Active theta = k * 1e-4 * dir;
      const PassiveSolution sol = solve_passive(p, theta, x);
      if (!sol.converged) break;
      x = sol.x;
      const Angles q = join(theta, x);
      const double exact = inverse_condition(p, q), bound = ReducedDynamics(p, q).inverse_condition_bound();
      ASSERT_LE(bound, exact * (1 + 1e-9)) << theta.transpose();
      ASSERT_GE(bound, exact / 6.0 * (1 - 1e-9)) << theta.transpose();
      if (bound < p.singularity_threshold) ++near;
    }
  }
  EXPECT_GT(near, 0);

  Spm4bSimulator sim(p);
  const Active dir(1, 1, -1);
  double det0 = passive_jacobian(p, sim.q()).determinant(), min_exact = 1.0;
  StepStatus st = StepStatus::kOk;
  int k = 0;
  for (; k < 20000 && st == StepStatus::kOk; ++k) {
    st = sim.step(0.5 * (1.0 * dir - sim.theta()) - 0.2 * sim.dtheta(), 1e-3);
    if (st == StepStatus::kLossOfAssembly) break;
    const double exact = inverse_condition(p, sim.q()), det = passive_jacobian(p, sim.q()).determinant();
    const bool svd_flags = exact < p.singularity_threshold || det * det0 < 0;
    ASSERT_EQ(st == StepStatus::kTypeIISingularity, svd_flags) << "step " << k << ", exact ratio " << exact;
    EXPECT_LE(sim.inverse_condition_bound(), exact * (1 + 1e-9));
    // What the plant logs is below the threshold exactly when the exact ratio is.
    ASSERT_EQ(sim.singularity_measure() < p.singularity_threshold, exact < p.singularity_threshold) << "step " << k;
    EXPECT_NEAR(sim.inverse_condition(), exact, 1e-12);  // the step's A: its Newton turns sin/cos, round-off apart
    min_exact = std::min(min_exact, exact);
  }
  std::printf("bound below the threshold at %d continuation postures; drive: status %d after %d steps, min exact "
              "ratio %.2e\n", near, static_cast<int>(st), k, min_exact);
  EXPECT_EQ(st, StepStatus::kTypeIISingularity);
}

TEST(Spm4b, SimulatorRejectsInvalidInputWithoutChangingState) {
  Spm4bSimulator sim;
  EXPECT_EQ(sim.step(Active(NAN, 0, 0), 1e-3), StepStatus::kInvalidInput);
  EXPECT_EQ(sim.step(Active::Zero(), 0.0), StepStatus::kInvalidInput);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.status(), StepStatus::kOk);
  EXPECT_THROW(Spm4bSimulator(Parameters{}, Active(1.2, 1.2, 1.2), Active::Zero(), reference_passive(Parameters{})),
               std::invalid_argument);
}

}  // namespace
}  // namespace teleop::robots::spm4b
